#include "core/house/actuation.h"

namespace heatmpc {

const char* ValveActuationName(ValveActuation a) {
  switch (a) {
    case ValveActuation::kRelays:
      return "relays";
    case ValveActuation::kRoomThermostats:
      return "room_thermostats";
  }
  return "relays";
}

const char* HeatPumpActuationName(HeatPumpActuation a) {
  switch (a) {
    case HeatPumpActuation::kSupplySetpoint:
      return "supply_setpoint";
    case HeatPumpActuation::kHeatingCurveOffset:
      return "heating_curve_offset";
    case HeatPumpActuation::kSgReady:
      return "sg_ready";
    case HeatPumpActuation::kEnableRelay:
      return "enable_relay";
  }
  return "supply_setpoint";
}

double HeatingCurveSupplyC(const std::vector<HeatingCurvePoint>& curve, double outdoor_c) {
  if (curve.empty()) return 0.0;
  if (outdoor_c <= curve.front().outdoor_c) return curve.front().supply_c;
  if (outdoor_c >= curve.back().outdoor_c) return curve.back().supply_c;
  for (size_t i = 1; i < curve.size(); ++i) {
    const HeatingCurvePoint& a = curve[i - 1];
    const HeatingCurvePoint& b = curve[i];
    if (outdoor_c <= b.outdoor_c) {
      const double span = b.outdoor_c - a.outdoor_c;
      if (span <= 0.0) return b.supply_c;
      return a.supply_c + (b.supply_c - a.supply_c) * (outdoor_c - a.outdoor_c) / span;
    }
  }
  return curve.back().supply_c;
}

}  // namespace heatmpc
