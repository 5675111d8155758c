#include "core/sim/closed_loop.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/control/grid_limits.h"
#include "core/control/thermostat_estimate.h"
#include "core/signals/tariffs.h"

namespace heatmpc {

StatusOr<ClosedLoopResult> RunClosedLoop(const HouseConfig& house, const Scenario& scenario,
                                         Controller& controller, const ClosedLoopOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto wall_start = Clock::now();
  const int n = static_cast<int>(house.rooms.size());
  if (Status s = ProblemsStatus("scenario", ValidateScenario(scenario, n)); !s.ok()) return s;
  if (!(controller.period_s() >= options.plant.step_s)) {
    return InvalidArgument("controller period shorter than the plant step");
  }
  const int days = static_cast<int>(scenario.duration_s() / kSecondsPerDay) + 1;
  StatusOr<Plant> created = Plant::Create(house, options.plant, scenario.start_time_s, days);
  if (!created.ok()) return created.status();
  Plant& plant = *created;
  const WeatherPoint first = WeatherAt(scenario.weather, scenario.start_time_s);
  plant.InitialiseSteadyState(ReferencesAt(scenario, scenario.start_time_s),
                              first.outdoor_temperature_k);
  // The grid operator's limits over the whole run and the last plan's horizon, known ahead.
  const int64_t horizon_s =
      std::llround(house.flex_mpc.horizon_steps * house.flex_mpc.sample_time_s);
  std::vector<GridLimitInterval> grid_limits =
      MergeGridLimits(house.grid_limits, options.pushed_grid_limits, scenario.start_time_s,
                      scenario.end_time_s + horizon_s + kSecondsPerDay);
  if (!grid_limits.empty()) {
    plant.SetGridLimits(grid_limits);
    controller.SetGridLimits(grid_limits);
  }
  Forecaster forecaster(scenario, house.solar, options.forecast);
  // The thermostat estimate from the house file the controller has (not the plant's truth),
  // as the server computes it from stored history: the simulation measures its error.
  KpiOptions kpi_options = options.kpis;
  if (!kpi_options.thermostat_electric_w) {
    kpi_options.thermostat_electric_w = ThermostatElectricPowerFunction(house);
  }
  KpiAccumulator kpis(plant.area_weights(), kpi_options);
  kpis.CountLowLoadStops();  // the plant knows them

  ClosedLoopResult result;
  result.controller = controller.name();
  Setpoints current;
  current.valves_open.assign(n, false);
  current.supply_temperature_k = KelvinFromCelsius(house.heat_pump.supply_temperature_min_c);
  const int64_t step_s = static_cast<int64_t>(options.plant.step_s);
  const int64_t period_s = static_cast<int64_t>(controller.period_s());
  const int64_t record_s = static_cast<int64_t>(options.record_period_s);
  int64_t next_control_s = scenario.start_time_s;
  bool previous_on = false;
  TimeSeriesRow row;
  int row_steps = 0;
  const int64_t total_s = scenario.end_time_s - scenario.start_time_s;
  int64_t next_progress_s = 0;
  std::vector<double> room_k(n), ref_k(n);

  for (int64_t t = scenario.start_time_s; t < scenario.end_time_s; t += step_s) {
    if (t >= next_control_s) {
      const WeatherPoint now = WeatherAt(scenario.weather, t);
      const Measurement measured =
          plant.Measure(now.outdoor_temperature_k, now.solar_irradiance_w_m2);
      const Forecasts& forecasts = forecaster.At(t);
      const std::vector<double>& references = ReferencesAt(scenario, t);
      if (scenario.references_scheduled && controller.UpcomingReferencePeriods() > 0) {
        // The schedule is known in advance; the references as data, not yet in force.
        std::vector<std::vector<double>> upcoming;
        for (int j = 0; j < controller.UpcomingReferencePeriods(); ++j) {
          upcoming.push_back(ReferencesAt(scenario, t + j * period_s));
        }
        controller.SetUpcomingReferences(std::move(upcoming));
      }
      const auto t0 = Clock::now();
      Setpoints sp = controller.Step(t, measured, forecasts, references);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      sp.valves_open.resize(n, false);
      kpis.AddControlStep(sp.source == SetpointSource::kFallback, ms,
                          sp.heat_pump_on && !previous_on);
      previous_on = sp.heat_pump_on;
      current = std::move(sp);
      next_control_s += period_s;
    }
    if ((t - scenario.start_time_s) % record_s == 0) {
      row = TimeSeriesRow();
      row.time_s = t;
      row.valves_open = current.valves_open;
      row.supply_command_k = current.supply_temperature_k;
      row.heat_pump_on = current.heat_pump_on;
      row.planned_heat_w =
          current.planned_heat_power_w.value_or(std::numeric_limits<double>::quiet_NaN());
      row.source = SetpointSourceName(current.source);
      row.not_following = controller.NotFollowing();
      row.price_dkk_per_kwh = PriceAt(scenario.prices, t);
      row_steps = 0;
    }
    const WeatherPoint w = WeatherAt(scenario.weather, t + step_s / 2);
    PlantEnvironment env{w.outdoor_temperature_k, w.solar_irradiance_w_m2, std::nullopt};
    if (!scenario.pv.empty()) env.pv_power_w = PvAt(scenario.pv, t + step_s / 2);
    const PlantStepResult r = plant.Step(current, env);
    const Eigen::VectorXd rooms = plant.room_temperatures_k();
    for (int i = 0; i < n; ++i) room_k[i] = rooms(i);
    ref_k = ReferencesAt(scenario, t);
    const double price = PriceAt(scenario.prices, t);
    KpiInterval interval{r.step_s, &room_k, &ref_k, r.electric_w, r.pv_w, r.heat_w, price};
    interval.start_time_s = t;
    if (house.forecast_sources.tariffs.export_rule != ExportRule::kNone) {
      interval.export_price_dkk_per_kwh =
          ExportPriceForBillDkkPerKwh(price, t, house.forecast_sources.tariffs);
    }
    interval.ambient_temperature_k = w.outdoor_temperature_k;
    interval.solar_intensity = w.solar_irradiance_w_m2 / house.solar.irradiance_full_scale_w_m2;
    kpis.AddInterval(interval);
    if (r.compressor_started) kpis.AddCompressorStart();
    if (r.low_load_stop) kpis.AddLowLoadStop();
    if (r.restart_refused) kpis.AddRefusedRestart();
    if (r.compressor_blocked_by_lock) kpis.AddCompressorSecondsInLocks(r.step_s);
    if (r.dimmed_by_cap) kpis.AddDimmedSeconds(r.step_s);
    row.grid_locked = row.grid_locked || r.grid_locked;

    ++row_steps;
    row.outdoor_temperature_k += w.outdoor_temperature_k;
    row.solar_irradiance_w_m2 += w.solar_irradiance_w_m2;
    row.supply_temperature_k += r.supply_temperature_k;
    row.compressor_on_fraction += r.compressor_on ? 1.0 : 0.0;
    row.heat_w += r.heat_w;
    row.electric_w += r.electric_w;
    row.pv_w += r.pv_w;
    row.grid_w += r.grid_w;
    const bool period_ends =
        (t + step_s - scenario.start_time_s) % record_s == 0 || t + step_s >= scenario.end_time_s;
    if (period_ends) {
      const double k = static_cast<double>(row_steps);
      row.outdoor_temperature_k /= k;
      row.solar_irradiance_w_m2 /= k;
      row.supply_temperature_k /= k;
      row.compressor_on_fraction /= k;
      row.heat_w /= k;
      row.electric_w /= k;
      row.pv_w /= k;
      row.grid_w /= k;
      row.room_temperature_k = room_k;
      row.reference_k = ref_k;
      result.rows.push_back(row);
    }
    if (options.progress && t - scenario.start_time_s >= next_progress_s) {
      options.progress(static_cast<double>(t - scenario.start_time_s) /
                       static_cast<double>(total_s));
      next_progress_s += total_s / 200 + 1;
    }
  }
  if (options.progress) options.progress(1.0);
  result.kpis = kpis.Finish();
  result.valve_configurations = plant.cached_configurations();
  result.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return result;
}

}  // namespace heatmpc
