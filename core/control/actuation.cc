#include "core/control/actuation.h"

#include <algorithm>
#include <cmath>

#include "core/common/units.h"

namespace heatmpc {
namespace {

// The whole multiples of step inside [lo, hi] (the range contains 0: ValidateActuation).
int LowestStep(const HeatingCurveOffsetConfig& o) {
  return static_cast<int>(std::ceil(o.offset_min_k / o.offset_step_k - 1e-9));
}
int HighestStep(const HeatingCurveOffsetConfig& o) {
  return static_cast<int>(std::floor(o.offset_max_k / o.offset_step_k + 1e-9));
}

double CurveSupplyK(const HouseConfig& house, double outdoor_k) {
  return KelvinFromCelsius(
      HeatingCurveSupplyC(house.actuation.heating_curve, CelsiusFromKelvin(outdoor_k)));
}

double PumpMinK(const HouseConfig& house) {
  return KelvinFromCelsius(house.heat_pump.supply_temperature_min_c);
}
double PumpMaxK(const HouseConfig& house) {
  return KelvinFromCelsius(house.heat_pump.supply_temperature_max_c);
}

}  // namespace

double SgReadySupplyK(const HouseConfig& house, int state, double outdoor_k) {
  const SgReadyConfig& sg = house.actuation.sg_ready;
  const double curve_k = CurveSupplyK(house, outdoor_k);
  double supply_k = 0.0;
  switch (state) {
    case 2:
      supply_k = curve_k;
      break;
    case 3:
      supply_k = curve_k + sg.state3_boost_k;
      break;
    case 4:
      supply_k = curve_k + sg.state4_boost_k;
      break;
    default:
      return 0.0;
  }
  // The pump never leaves its own supply range, whatever the boost.
  return std::clamp(supply_k, PumpMinK(house), PumpMaxK(house));
}

SupplyChoices AllowedSupply(const HouseConfig& house, double outdoor_k) {
  SupplyChoices out;
  const double min_k = PumpMinK(house), max_k = PumpMaxK(house);
  const ActuationConfig& a = house.actuation;
  out.lower_k = min_k;
  out.upper_k = max_k;
  if (a.heat_pump == HeatPumpActuation::kSupplySetpoint) return out;
  out.restricted = true;
  const double curve_k = std::clamp(CurveSupplyK(house, outdoor_k), min_k, max_k);
  switch (a.heat_pump) {
    case HeatPumpActuation::kHeatingCurveOffset: {
      const HeatingCurveOffsetConfig& o = a.curve_offset;
      for (int k = LowestStep(o); k <= HighestStep(o); ++k) {
        const double supply_k = curve_k + k * o.offset_step_k;
        if (supply_k >= min_k - 1e-9 && supply_k <= max_k + 1e-9) out.choices_k.push_back(supply_k);
      }
      break;
    }
    case HeatPumpActuation::kSgReady:
      out.choices_k.push_back(SgReadySupplyK(house, 2, outdoor_k));
      out.choices_k.push_back(SgReadySupplyK(house, 3, outdoor_k));
      if (a.sg_ready.state4_allowed) out.choices_k.push_back(SgReadySupplyK(house, 4, outdoor_k));
      break;
    case HeatPumpActuation::kEnableRelay:
    case HeatPumpActuation::kSupplySetpoint:
      out.choices_k.push_back(curve_k);
      break;
  }
  std::sort(out.choices_k.begin(), out.choices_k.end());
  out.choices_k.erase(std::unique(out.choices_k.begin(), out.choices_k.end(),
                                  [](double x, double y) { return std::abs(x - y) < 1e-9; }),
                      out.choices_k.end());
  if (out.choices_k.empty()) out.choices_k.push_back(curve_k);  // the curve is in range
  out.lower_k = out.choices_k.front();
  out.upper_k = out.choices_k.back();
  return out;
}

void RestrictToProfile(const HouseConfig& house, double outdoor_k, ComfortMpcInputs* inputs) {
  const SupplyChoices allowed = AllowedSupply(house, outdoor_k);
  if (!allowed.restricted) return;
  inputs->supply_lower_k = allowed.lower_k;
  inputs->supply_upper_k = allowed.upper_k;
  inputs->first_supply_choices_k = allowed.choices_k;
}

ActuationCommands TranslateSetpoints(const HouseConfig& house, const Setpoints& s, double outdoor_k,
                                     const std::vector<double>& reference_k) {
  ActuationCommands c;
  const ActuationConfig& a = house.actuation;
  const double curve_k = CurveSupplyK(house, outdoor_k);
  switch (a.heat_pump) {
    case HeatPumpActuation::kSupplySetpoint:
      c.heat_pump_enable = s.heat_pump_on;
      c.supply_setpoint_k = s.supply_temperature_k;
      break;
    case HeatPumpActuation::kHeatingCurveOffset: {
      const HeatingCurveOffsetConfig& o = a.curve_offset;
      const int lowest = LowestStep(o), highest = HighestStep(o);
      int k = lowest;
      if (s.heat_pump_on) {
        k = static_cast<int>(std::lround((s.supply_temperature_k - curve_k) / o.offset_step_k));
        k = std::clamp(k, lowest, highest);
      }
      c.curve_offset_k = k * o.offset_step_k;
      c.curve_supply_k = std::clamp(curve_k + *c.curve_offset_k, PumpMinK(house), PumpMaxK(house));
      c.heat_pump_enable = s.heat_pump_on;
      break;
    }
    case HeatPumpActuation::kSgReady: {
      if (!s.heat_pump_on) {
        c.sg_ready_state = a.sg_ready.lock_allowed ? 1 : 2;
        break;
      }
      int best = 2;
      double best_distance = std::abs(SgReadySupplyK(house, 2, outdoor_k) - s.supply_temperature_k);
      for (int state : {3, 4}) {
        if (state == 4 && !a.sg_ready.state4_allowed) continue;
        const double d = std::abs(SgReadySupplyK(house, state, outdoor_k) - s.supply_temperature_k);
        if (d < best_distance - 1e-9) {
          best = state;
          best_distance = d;
        }
      }
      c.sg_ready_state = best;
      break;
    }
    case HeatPumpActuation::kEnableRelay:
      c.heat_pump_enable = s.heat_pump_on;
      break;
  }
  const size_t n = house.rooms.size();
  std::vector<bool> open = s.valves_open;
  open.resize(n, false);
  // SG-Ready without the lock: state 2 runs the pump wherever water flows, so "off" closes
  // every circuit.
  if (a.heat_pump == HeatPumpActuation::kSgReady && !s.heat_pump_on) open.assign(n, false);
  if (a.valves == ValveActuation::kRelays) {
    c.relay_on = open;
  } else {
    const RoomThermostatActuationConfig& t = a.room_thermostats;
    const double lo_k = KelvinFromCelsius(t.target_min_c), hi_k = KelvinFromCelsius(t.target_max_c);
    const double fallback_k = KelvinFromCelsius(house.comfort.default_reference_c);
    for (size_t i = 0; i < n; ++i) {
      const double r =
          i < reference_k.size() && std::isfinite(reference_k[i]) ? reference_k[i] : fallback_k;
      c.thermostat_target_k.push_back(
          std::clamp(open[i] ? r + t.shift_k : r - t.shift_k, lo_k, hi_k));
    }
  }
  return c;
}

}  // namespace heatmpc
