#pragma once
// The house file's optional "actuation" section (docs/house-file.md, "actuation"): read and
// written here so that house_file.cc only calls in. The layout:
//   "actuation": {
//     "valves": {"profile": "relays"}
//             | {"profile": "room_thermostats", "shift_k", "deadband_k", "target_min_c",
//                "target_max_c"},
//     "heat_pump": {"profile": "supply_setpoint"}
//                | {"profile": "heating_curve_offset", "curve": [[outdoor_c, supply_c], ...],
//                   "offset_min_k", "offset_max_k", "offset_step_k"}
//                | {"profile": "sg_ready", "curve", "state3_boost_k", "state4_boost_k",
//                   "lock_allowed", "state4_allowed"}
//                | {"profile": "enable_relay", "curve"},
//     "following": {"not_following_after_s", "supply_tolerance_k"}}
// Every part is optional; an absent section is today's behaviour (relays, supply setpoint).
// Fields of another profile are refused as unknown. The rules (curve order, ranges) are
// ValidateActuation's (core/house/actuation_rules.h), run by ValidateHouse.
//
// Thread-safety: free functions.

#include <nlohmann/json.hpp>
#include <vector>

#include "core/house/house.h"

namespace heatmpc {

// Reads document["actuation"] into *config when present and removes it from the document
// (so the caller's unknown-field check does not see it); problems carry JSON pointers.
void ReadActuationSection(nlohmann::json* document, ActuationConfig* config,
                          FieldProblems* problems);

// Writes config as document["actuation"], or nothing when it is all defaults (old files
// stay as they were).
void WriteActuationSection(const ActuationConfig& config, nlohmann::json* document);

}  // namespace heatmpc
