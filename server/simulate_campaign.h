#pragma once
// heatmpc simulate --campaign (docs/simulation.md, "Campaign").

#include <cstdint>
#include <string>
#include <vector>

#include "core/house/house.h"
#include "core/sim/closed_loop.h"

namespace heatmpc::cli {

struct CampaignOptions {
  std::vector<std::string> scenarios = {"dtu-2021-01", "dtu-2024-12"};
  // Plant families, each run on every scenario and seed (docs/comfort-every-room.md):
  // "uniform": every parameter times (1 + perturbation u), u ~ U[-1, 1];
  // "lognormal" (harder): every parameter, walls included, times exp(lognormal_sigma z),
  // z ~ N(0, 1), and a supply that lags its setpoint by lognormal_supply_lag_s.
  std::vector<std::string> families = {"uniform", "lognormal"};
  int seeds = 6;  // plant seeds first_seed .. first_seed + seeds - 1
  uint64_t first_seed = 1;
  double perturbation = 0.25;  // every plant parameter times (1 + f u), u ~ U[-1, 1]
  double lognormal_sigma = 0.15;
  double lognormal_supply_lag_s = 1800.0;  // first-order time constant (uniform: 600 s)
  // Compressor rest after a low-load stop, s: a real pump locks out for 3 h (thesis 4.3).
  double low_load_lockout_s = 10800.0;
  // Discomfort: cold K h below reference - band_cold_k, warm K h above reference +
  // band_warm_k (the house file's comfort band by default, issue 30).
  double band_cold_k = 0.5;
  double band_warm_k = 1.5;
  int days = 0;  // 0: each scenario's own length
  int jobs = 2;
  std::string data_dir;
  std::string json;  // every run's KPIs, per room, and the targets
  // Shadow mode, then the fitted house (docs/identification.md, "Closed loop"): > 0 fits the
  // multi-zone model (core/identification) to the thermostat run's first fit_days plus
  // fit_holdout_days of history and runs the MPC again with the fitted house as its model
  // (if the fit is accepted; else the default), against the same plant.
  int fit_days = 0;
  double fit_holdout_days = 3.0;
  bool fit_daily_gains = false;
  // The single-zone section too (thesis 4.2; the flex MPC's and KF's model), when its own
  // validation accepts it.
  bool fit_single_zone = false;
  // >= 0: the fitted house's EKF heat-disturbance variance, W^2 per sample (the fit keeps
  // the prior's ekf section; docs/identification.md measured that it should follow the
  // fitted house). < 0: keep it.
  double fit_ekf_disturbance_w2 = -1.0;
  // Non-empty: write <scenario>-seed<N>-fitted.json (the fitted house, accepted or not) and
  // <scenario>-seed<N>-{rbc,mpc,mpc-fitted}.csv there.
  std::string fit_out_dir;
};

// Runs rbc and mpc on every (scenario, seed), prints the table and the totals; 0 when every
// run finished (targets missed are reported, not an error).
// The 15-minute series of one closed-loop run as CSV (simulate --csv); false when the file
// cannot be written.
bool WriteSimulationCsv(const std::string& path, const HouseConfig& house,
                        const ClosedLoopResult& result);

int RunCampaign(const HouseConfig& house, const CampaignOptions& options);

}  // namespace heatmpc::cli
