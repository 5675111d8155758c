#include "core/control/rule_based_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/units.h"
#include "core/control/actuation.h"

namespace heatmpc {

double HeatingCurveSupplyK(const RuleBasedOptions& o, const HeatPumpConfig& hp,
                           double mean_reference_k, double outdoor_k, double mean_room_error_k) {
  const double influence_k = std::clamp(o.room_influence_gain * mean_room_error_k,
                                        -o.room_influence_max_k, o.room_influence_max_k);
  const double supply_k = mean_reference_k + o.curve_offset_k +
                          o.curve_slope * (mean_reference_k - outdoor_k) + influence_k;
  return std::clamp(supply_k, KelvinFromCelsius(hp.supply_temperature_min_c),
                    KelvinFromCelsius(hp.supply_temperature_max_c));
}

FieldProblems RuleBasedOptions::Validate() const {
  FieldProblems problems;
  if (!(deadband_k > 0.0 && deadband_k <= 3.0))
    problems.push_back({"deadband_k", "must be in (0, 3]"});
  if (!(curve_slope >= 0.0 && curve_slope <= 3.0))
    problems.push_back({"curve_slope", "must be in [0, 3]"});
  if (!(outdoor_filter_time_constant_s >= 0.0))
    problems.push_back({"outdoor_filter_time_constant_s", "must be >= 0"});
  if (!(room_influence_gain >= 0.0)) problems.push_back({"room_influence_gain", "must be >= 0"});
  if (!(room_influence_max_k >= 0.0)) problems.push_back({"room_influence_max_k", "must be >= 0"});
  if (!(min_demand_flow_share >= 0.0 && min_demand_flow_share <= 1.0))
    problems.push_back({"min_demand_flow_share", "must be in [0, 1]"});
  if (!(urgent_error_k > 0.0)) problems.push_back({"urgent_error_k", "must be > 0"});
  if (!(period_s > 0.0)) problems.push_back({"period_s", "must be > 0"});
  return problems;
}

RuleBasedOptions RuleBasedOptions::CommissionedFor(const HouseConfig& house) {
  RuleBasedOptions o;
  // Steady state of each room at the design condition with its valve open (eqs. 3.8, 3.17):
  // Q = U_a (T_ref - T_design), T_f = T_ref + Q / U_f, T_sup = T_f + Q / (c q b).
  const double reference_c = house.comfort.default_reference_c;
  const double delta_k = reference_c - o.design_outdoor_temperature_c;
  double worst_supply_c = reference_c;
  for (const RoomConfig& r : house.rooms) {
    const double q_w = r.ambient_conductance_w_per_k * delta_k;
    const double supply_c =
        reference_c + q_w / r.floor_conductance_w_per_k +
        q_w / (house.water_specific_heat_j_per_kg_k * r.nominal_flow_kg_per_s * r.floor_bias);
    worst_supply_c = std::max(worst_supply_c, supply_c);
  }
  // 10 % margin on the lift above the reference, as heat-loss calculations carry.
  o.curve_slope =
      std::clamp(1.1 * (worst_supply_c - reference_c - o.curve_offset_k) / delta_k, 0.2, 1.5);
  return o;
}

RuleBasedController::RuleBasedController(const HouseConfig& house, const RuleBasedOptions& options)
    : house_(house), options_(options), valve_open_(house.rooms.size(), false) {}

Setpoints RuleBasedController::Step(int64_t time_s, const Measurement& latest,
                                    const Forecasts& forecasts,
                                    const std::vector<double>& references_k) {
  const int n = static_cast<int>(house_.rooms.size());
  const HeatPumpConfig& hp = house_.heat_pump;
  Setpoints sp;
  sp.time_s = time_s;
  sp.valid_until_s = time_s + static_cast<int64_t>(options_.period_s);
  sp.source = SetpointSource::kRuleBased;

  // Outdoor temperature: the measurement, else the first forecast point, filtered.
  std::optional<double> outdoor_k = latest.outdoor_temperature_k;
  if (!outdoor_k && !forecasts.weather.empty()) {
    outdoor_k = forecasts.weather.front().outdoor_temperature_k;
  }
  if (outdoor_k) {
    if (!have_filter_) {
      outdoor_filtered_k_ = *outdoor_k;
      have_filter_ = true;
    } else {
      const double dt = static_cast<double>(time_s - last_time_s_);
      const double alpha = options_.outdoor_filter_time_constant_s > 0.0
                               ? 1.0 - std::exp(-dt / options_.outdoor_filter_time_constant_s)
                               : 1.0;
      outdoor_filtered_k_ += alpha * (*outdoor_k - outdoor_filtered_k_);
    }
  }
  last_time_s_ = time_s;

  // Thermostats; a room without a reading keeps its valve state.
  const double half_band = 0.5 * options_.deadband_k;
  double area_sum = 0.0, error_sum = 0.0, open_flow = 0.0, total_flow = 0.0;
  double ref_mean_k = 0.0, ref_area = 0.0;
  bool urgent = false;
  for (int i = 0; i < n; ++i) {
    const RoomConfig& r = house_.rooms[i];
    const double ref = references_k[i];
    ref_mean_k += r.floor_area_m2 * ref;
    ref_area += r.floor_area_m2;
    total_flow += r.nominal_flow_kg_per_s;
    const std::optional<double> t = i < static_cast<int>(latest.room_temperature_k.size())
                                        ? latest.room_temperature_k[i]
                                        : std::nullopt;
    if (t) {
      if (*t < ref - half_band) valve_open_[i] = true;
      if (*t > ref + half_band) valve_open_[i] = false;
      if (*t < ref - options_.urgent_error_k) urgent = true;
      area_sum += r.floor_area_m2;
      error_sum += r.floor_area_m2 * (ref - *t);
    }
    if (valve_open_[i]) open_flow += r.nominal_flow_kg_per_s;
  }
  ref_mean_k /= ref_area;
  const double mean_error_k = area_sum > 0.0 ? error_sum / area_sum : 0.0;

  // Heat pump on/off with minimum on- and off-times.
  const double since_switch_s = switched_at_s_ ? static_cast<double>(time_s - *switched_at_s_)
                                               : std::numeric_limits<double>::infinity();
  const bool want_on =
      open_flow > 0.0 && (urgent || open_flow >= options_.min_demand_flow_share * total_flow);
  if (!heat_pump_on_ && want_on && since_switch_s >= hp.min_off_time_s) {
    heat_pump_on_ = true;
    switched_at_s_ = time_s;
  } else if (heat_pump_on_ && open_flow <= 0.0 && since_switch_s >= hp.min_on_time_s) {
    heat_pump_on_ = false;
    switched_at_s_ = time_s;
  }

  // Heating curve with room influence.
  const double outdoor = have_filter_ ? outdoor_filtered_k_ : ref_mean_k;
  sp.supply_temperature_k = HeatingCurveSupplyK(options_, hp, ref_mean_k, outdoor, mean_error_k);
  sp.heat_pump_on = heat_pump_on_;
  sp.valves_open = valve_open_;

  // Expected heat: open flow times the lift over the measured return temperature.
  double planned_w = 0.0;
  if (heat_pump_on_) {
    const double return_k = latest.return_temperature_k.value_or(
        latest.supply_temperature_k.value_or(sp.supply_temperature_k - 5.0));
    planned_w =
        std::max(0.0, house_.water_specific_heat_j_per_kg_k * open_flow *
                          (sp.supply_temperature_k - std::min(return_k, sp.supply_temperature_k)));
  }
  sp.planned_heat_power_w = planned_w;
  // The baseline's outdoor temperature is the one it has (unfiltered when measured); its
  // references are the thermostats' own.
  sp.actuation = TranslateSetpoints(house_, sp, outdoor_k.value_or(outdoor), references_k);
  return sp;
}

}  // namespace heatmpc
