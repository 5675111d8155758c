#pragma once
// The wire form of grid limits pushed by the grid operator's signal (PUT .../grid-limits,
// docs/installation.md, "Grid limits"): absolute intervals, like a forecast.
//   {"intervals": [{"from": ISO-8601, "to": ISO-8601, "lock": true}
//                | {"from": ..., "to": ..., "electric_power_max_w": 4200}]}
// Errors name the field (/intervals/2/to); nothing is partly taken.

#include <nlohmann/json.hpp>
#include <vector>

#include "core/common/status.h"
#include "core/house/house.h"
#include "service/house_runtime.h"

namespace heatmpc::service {

// Parses and checks the body against the house (its grid_limits section's max_locks_per_day
// counts the house file's windows and these together).
Status ParseGridLimits(const nlohmann::json& body, const HouseConfig& house,
                       std::vector<GridLimitInterval>* intervals);
nlohmann::json GridLimitIntervalsJson(const std::vector<GridLimitInterval>& intervals);
// GET .../grid-limits: {"pushed": [...], "in_force_next_48h": [...], "from", "max_locks_per_day"}:
// the pushed intervals as set, and every lock and cap in force over the 48 h from the
// house's clock (the house file's windows with the pushed intervals).
nlohmann::json GridLimitsResourceJson(const HouseSnapshot& snapshot, const HouseConfig& house);

}  // namespace heatmpc::service
