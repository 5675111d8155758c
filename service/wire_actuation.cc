#include "service/wire_actuation.h"

#include "core/common/units.h"

namespace heatmpc::service {

using nlohmann::json;

std::pair<bool, bool> SgReadyRelays(int state) {
  switch (state) {
    case 1:
      return {true, false};
    case 3:
      return {false, true};
    case 4:
      return {true, true};
    default:
      return {false, false};
  }
}

namespace {

// Which heat-pump commands the control loop filled, the house's own profile first: a house
// file with sg_ready whose loop filled sg_ready_state gets the SG-Ready block even if a
// supply setpoint was filled too.
bool Filled(const ActuationCommands& a, HeatPumpActuation profile) {
  switch (profile) {
    case HeatPumpActuation::kSupplySetpoint:
      // Its on/off is the enable command; either half filled makes the block.
      return a.supply_setpoint_k.has_value() || a.heat_pump_enable.has_value();
    case HeatPumpActuation::kHeatingCurveOffset:
      return a.curve_offset_k.has_value();
    case HeatPumpActuation::kSgReady:
      return a.sg_ready_state.has_value() && *a.sg_ready_state >= 1 && *a.sg_ready_state <= 4;
    case HeatPumpActuation::kEnableRelay:
      return a.heat_pump_enable.has_value();
  }
  return false;
}

json HeatPumpJson(const Setpoints& sp, const HouseConfig& house) {
  const ActuationCommands& a = sp.actuation;
  std::optional<HeatPumpActuation> profile;
  for (HeatPumpActuation p : {house.actuation.heat_pump, HeatPumpActuation::kSupplySetpoint,
                              HeatPumpActuation::kHeatingCurveOffset, HeatPumpActuation::kSgReady,
                              HeatPumpActuation::kEnableRelay}) {
    if (Filled(a, p)) {
      profile = p;
      break;
    }
  }
  json j = {
      {"profile", HeatPumpActuationName(profile.value_or(HeatPumpActuation::kSupplySetpoint))}};
  switch (profile.value_or(HeatPumpActuation::kSupplySetpoint)) {
    case HeatPumpActuation::kSupplySetpoint:
      // Derived (nothing filled): the plain setpoints are this profile's commands.
      j["on"] = a.heat_pump_enable.value_or(sp.heat_pump_on);
      j["supply_temperature_c"] =
          CelsiusForOutput(a.supply_setpoint_k.value_or(sp.supply_temperature_k));
      break;
    case HeatPumpActuation::kHeatingCurveOffset:
      j["offset_k"] = *a.curve_offset_k;
      j["curve_supply_c"] =
          a.curve_supply_k ? json(CelsiusForOutput(*a.curve_supply_k)) : json(nullptr);
      break;
    case HeatPumpActuation::kSgReady: {
      const auto [relay_1, relay_2] = SgReadyRelays(*a.sg_ready_state);
      j["state"] = *a.sg_ready_state;
      j["relay_1"] = relay_1;
      j["relay_2"] = relay_2;
      break;
    }
    case HeatPumpActuation::kEnableRelay:
      j["on"] = *a.heat_pump_enable;
      break;
  }
  return j;
}

json ValvesJson(const Setpoints& sp, const HouseConfig& house) {
  const ActuationCommands& a = sp.actuation;
  const size_t n = house.rooms.size();
  const bool thermostats = a.thermostat_target_k.size() == n && n > 0;
  const bool relays = a.relay_on.size() == n && n > 0;
  // The house's profile first when the loop filled both.
  const bool use_thermostats =
      thermostats && (house.actuation.valves == ValveActuation::kRoomThermostats || !relays);
  json rooms = json::object();
  for (size_t i = 0; i < n; ++i) {
    if (use_thermostats) {
      rooms[house.rooms[i].id] = {{"target_c", CelsiusForOutput(a.thermostat_target_k[i])}};
    } else {
      const bool on = relays ? a.relay_on[i] : i < sp.valves_open.size() && sp.valves_open[i];
      rooms[house.rooms[i].id] = {{"on", on}};
    }
  }
  return {{"profile", ValveActuationName(use_thermostats ? ValveActuation::kRoomThermostats
                                                         : ValveActuation::kRelays)},
          {"rooms", rooms}};
}

}  // namespace

json ActuationJson(const Setpoints& sp, const HouseConfig& house) {
  return {{"heat_pump", HeatPumpJson(sp, house)}, {"valves", ValvesJson(sp, house)}};
}

}  // namespace heatmpc::service
