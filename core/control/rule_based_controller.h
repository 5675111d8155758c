#pragma once
// The rule-based baseline: what a competent installer would commission in a heat-pump,
// underfloor-heated house (docs/simulation.md, "Baseline controller").
//
// * Room thermostats with a deadband: a room's valve opens when its measured temperature
//   falls below reference - deadband_k/2 and closes above reference + deadband_k/2.
// * Weather-compensated heating curve: supply = T_ref,mean + curve_offset_k +
//   curve_slope * (T_ref,mean - T_out,filtered) + room influence, clamped to the heat
//   pump's supply range. T_out is filtered with a first-order filter of
//   outdoor_filter_time_constant_s (the building's slab reacts slowly). The room influence
//   (a standard feature of such controllers) shifts the curve by room_influence_gain per
//   kelvin of area-weighted mean room error, clamped to +-room_influence_max_k.
//   CommissionedFor(house) sets the slope from the house's design heat loss: the supply
//   the worst room needs at design_outdoor_temperature_c with its valve open, plus a
//   margin, as an installer does from the heat-loss calculation.
// * Heat pump on/off with anti-short-cycling: on when rooms with open valves hold at
//   least min_demand_flow_share of the total nominal flow (or any room is more than
//   urgent_error_k below its reference), off when no valve is open; never off before
//   min_on_time_s and never on inside min_off_time_s after switching off (the house's
//   heat-pump limits, 1 h and 3 h).
//
// Thread-safety: one thread at a time (keeps thermostat and timer state).

#include <climits>
#include <optional>
#include <string>
#include <vector>

#include "core/common/problems.h"
#include "core/control/controller.h"
#include "core/house/house.h"

namespace heatmpc {

struct RuleBasedOptions {
  double deadband_k = 0.5;      // full thermostat hysteresis, K
  double curve_offset_k = 1.0;  // supply above the reference at T_out = T_ref
  double curve_slope = 0.45;    // K supply per K of (T_ref - T_out)
  double outdoor_filter_time_constant_s = 3 * 3600.0;
  double room_influence_gain = 2.0;  // K supply per K mean room error
  double room_influence_max_k = 3.0;
  double min_demand_flow_share = 0.2;           // share of nominal flow calling before starting
  double urgent_error_k = 0.75;                 // a room this far below starts the heat pump
  double design_outdoor_temperature_c = -12.0;  // DS 418 design temperature for Denmark
  double period_s = 900.0;

  // Every problem, each naming its field (the option's name) and the rule; empty: valid.
  FieldProblems Validate() const;
  // Defaults with the heating-curve slope from the house's design heat loss.
  static RuleBasedOptions CommissionedFor(const HouseConfig& house);
};

// The commissioned heating curve without filter state (also the hierarchy's fallback):
// supply = T_ref,mean + offset + slope (T_ref,mean - T_out) + room influence, clamped to the
// heat pump's supply range. mean_room_error_k = mean reference minus mean room, K.
double HeatingCurveSupplyK(const RuleBasedOptions& options, const HeatPumpConfig& heat_pump,
                           double mean_reference_k, double outdoor_k, double mean_room_error_k);

class RuleBasedController : public Controller {
 public:
  RuleBasedController(const HouseConfig& house, const RuleBasedOptions& options);

  std::string name() const override { return "rbc"; }
  double period_s() const override { return options_.period_s; }
  Setpoints Step(int64_t time_s, const Measurement& latest, const Forecasts& forecasts,
                 const std::vector<double>& references_k) override;
  const RuleBasedOptions& options() const { return options_; }

 private:
  HouseConfig house_;
  RuleBasedOptions options_;
  std::vector<bool> valve_open_;
  bool heat_pump_on_ = false;
  bool have_filter_ = false;
  double outdoor_filtered_k_ = 0.0;
  int64_t last_time_s_ = 0;
  std::optional<int64_t> switched_at_s_;  // none: never switched
};

}  // namespace heatmpc
