#pragma once
// The setpoints in the commands of the house's actuation profile (the "actuation" block of
// GET .../setpoints and of the MQTT topic P/H/setpoints; docs/home-automation.md,
// "Actuation"): what a Home Assistant blueprint or a Node-RED flow forwards to the house's
// own relays, heat-pump inputs and thermostats.
//
//   {"heat_pump": {"profile": "supply_setpoint", "on": true, "supply_temperature_c": 33.0}
//               | {"profile": "heating_curve_offset", "offset_k": 2, "curve_supply_c": 31.0}
//               | {"profile": "sg_ready", "state": 3, "relay_1": false, "relay_2": true}
//               | {"profile": "enable_relay", "on": true},
//    "valves": {"profile": "relays", "rooms": {"0.1": {"on": true}, ...}}
//            | {"profile": "room_thermostats", "rooms": {"0.1": {"target_c": 23.0}, ...}}}
//
// Each part is serialised from what Setpoints::actuation carries (filled by the control
// loop for the house's profile). A part the control loop left empty is derived from the
// plain setpoints in the default profile (supply_setpoint: heat_pump_on and
// supply_temperature_k; relays: valves_open), so the block is always present and never
// contradicts the rest of the body.
//
// Thread-safety: pure functions.

#include <nlohmann/json.hpp>
#include <utility>

#include "core/house/house.h"
#include "core/signals/signals.h"

namespace heatmpc::service {

// SG-Ready's two relays for a state 1-4 (BWP: 1 = 1:0 lock, 2 = 0:0 normal, 3 = 0:1
// recommended on, 4 = 1:1 forced on). {false, false} (normal) outside 1-4.
std::pair<bool, bool> SgReadyRelays(int state);

nlohmann::json ActuationJson(const Setpoints& setpoints, const HouseConfig& house);

}  // namespace heatmpc::service
