#pragma once
// Runs one controller against the plant through a scenario: every plant step (60 s) the
// plant integrates the setpoints in force; every controller period (900 s) the
// controller gets the time, a noisy measurement, the forecasts known then and the room
// references, and its answer is timed and applied. KPIs are accumulated from every plant
// step; a time-series row is recorded every record_period_s.
//
// The same plant seed, forecast seed and scenario give the same plant, weather, prices,
// sensor noise and forecast errors for every controller, so comparisons are fair.
//
// Thread-safety: a free function; the controller is used from the calling thread only.

#include <functional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/control/controller.h"
#include "core/house/house.h"
#include "core/kpis/kpis.h"
#include "core/scenario/scenario.h"
#include "core/sim/forecaster.h"
#include "core/sim/plant.h"

namespace heatmpc {

struct ClosedLoopOptions {
  PlantOptions plant;
  ForecastOptions forecast;
  KpiOptions kpis;
  double record_period_s = 900.0;  // time-series rows (means over the period)
  // Grid limits besides the house file's windows (house.grid_limits), as if pushed over
  // REST/MQTT. Both reach the controller (Controller::SetGridLimits) and the plant, which
  // keeps the compressor off in a lock whatever it is told.
  std::vector<GridLimitInterval> pushed_grid_limits;
  // Called now and then with the simulated fraction done (0..1); may be empty.
  std::function<void(double)> progress;
};

// Means over one record period, or the value at its end (temperatures).
struct TimeSeriesRow {
  int64_t time_s = 0;  // start of the period
  std::vector<double> room_temperature_k;
  std::vector<double> reference_k;
  std::vector<bool> valves_open;  // as commanded at the period's start
  double outdoor_temperature_k = 0.0;
  double solar_irradiance_w_m2 = 0.0;
  double supply_temperature_k = 0.0;  // mean
  double supply_command_k = 0.0;
  bool heat_pump_on = false;  // command
  double compressor_on_fraction = 0.0;
  bool grid_locked = false;  // some plant step of the period lay in a lock
  double heat_w = 0.0;
  double planned_heat_w = 0.0;  // NaN when the controller gave no plan
  double electric_w = 0.0;
  double pv_w = 0.0;
  double grid_w = 0.0;
  double price_dkk_per_kwh = 0.0;
  std::string source;
  // Actuators the controller judged not following at the period's start (following.h).
  std::vector<std::string> not_following;
};

struct ClosedLoopResult {
  std::string controller;
  Kpis kpis;
  std::vector<TimeSeriesRow> rows;
  double wall_s = 0.0;
  size_t valve_configurations = 0;  // distinct matrix exponentials the plant computed
};

StatusOr<ClosedLoopResult> RunClosedLoop(const HouseConfig& house, const Scenario& scenario,
                                         Controller& controller, const ClosedLoopOptions& options);

}  // namespace heatmpc
