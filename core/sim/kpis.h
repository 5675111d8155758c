#pragma once
// Closed-loop key performance indicators (docs/simulation.md, "KPIs").
//
// * Thermal discomfort, BOPTEST style: per zone, the time integral of the distance of
//   the room temperature outside the band [reference - band_k, reference + band_k],
//   in K h. Reported per zone, as the mean over zones and for the worst zone, and split
//   into too cold and too warm.
// * comfort_rms_mean_k: the thesis's measure (eq. 10.1): RMS over time of the
//   area-weighted mean room temperature minus the area-weighted mean reference.
// * Energies (kWh): heat into the slabs, heat-pump electricity, grid import.
// * cost_dkk: integral of spot price times grid import.
// * hp_starts: compressor starts; controller_starts: off->on commands; refused_restarts:
//   plant steps where an on-command was refused inside the minimum off-time.
// * fallback_steps: control steps whose setpoints have source kFallback.
// * step_ms_median / step_ms_p99: controller time per control step (nearest rank).
// Samples are time-weighted by their step length, so any integration step works.
//
// Thread-safety: one thread at a time.

#include <string>
#include <vector>

#include "core/signals/signals.h"

namespace heatmpc {

struct KpiOptions {
  double band_k = 1.0;  // comfort band half-width around each room's reference, K
};

struct Kpis {
  std::vector<double> discomfort_kh_per_zone;
  double discomfort_kh_mean_zone = 0.0;
  double discomfort_kh_worst_zone = 0.0;
  double discomfort_kh_total = 0.0;
  double discomfort_cold_kh_total = 0.0;
  double discomfort_warm_kh_total = 0.0;
  double comfort_rms_mean_k = 0.0;
  double heat_kwh = 0.0;
  double electric_kwh = 0.0;
  double grid_kwh = 0.0;
  double pv_kwh = 0.0;
  double cost_dkk = 0.0;
  int hp_starts = 0;
  int controller_starts = 0;
  int refused_restarts = 0;
  int fallback_steps = 0;
  int control_steps = 0;
  double step_ms_median = 0.0;
  double step_ms_p99 = 0.0;
  double step_ms_max = 0.0;
  double simulated_hours = 0.0;
};

class KpiAccumulator {
 public:
  KpiAccumulator(std::vector<double> area_weights, const KpiOptions& options);

  struct PlantSample {
    double step_s = 0.0;
    const std::vector<double>* room_temperatures_k = nullptr;
    const std::vector<double>* references_k = nullptr;
    double heat_w = 0.0, electric_w = 0.0, grid_w = 0.0, pv_w = 0.0;
    double price_dkk_per_kwh = 0.0;
    bool compressor_started = false;
    bool restart_refused = false;
  };
  void AddPlantSample(const PlantSample& sample);
  void AddControlStep(const Setpoints& setpoints, double step_ms, bool commanded_start);
  Kpis Finish() const;

 private:
  std::vector<double> weights_;
  KpiOptions options_;
  Kpis kpis_;
  std::vector<double> cold_ks_, warm_ks_;  // per zone, K s
  double squared_error_k2s_ = 0.0, time_s_ = 0.0;
  std::vector<double> step_ms_;
};

// Nearest-rank percentile (p in (0, 1]) of a sample; 0 for an empty one.
double NearestRankPercentile(std::vector<double> values, double p);

}  // namespace heatmpc
