#pragma once
// Frost-safe heating (docs/closed-loop.md, "When things go wrong"): what a house is told when its
// measurements have stopped. The fallback rule (room thermostats on the valves, the
// commissioned heating curve) against the frost reference, under the heat pump's minimum
// off-time. Pure: the service evaluates it at read time, so a house whose sensor feed died
// is told frost-safe heating even though no step runs.
//
// Thread-safety: a free function.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/house/actuation.h"
#include "core/house/house.h"
#include "core/signals/signals.h"

namespace heatmpc {

struct FrostSafeInputs {
  int64_t slot_s = 0;                      // the slot the setpoint is for
  std::vector<double> room_temperature_k;  // best known per room (estimates when stale)
  double outdoor_temperature_k = 273.15;   // best known
  bool heat_pump_on = false;               // as last commanded
  std::optional<int64_t> heat_pump_switched_s;
  // The grid operator's limits (ControlStepInputs::grid_limits): a lock switches the heat
  // pump off, a cap lowers the supply (the rooms stand in for the floors, which only
  // overstates the heat, so the electric power stays under the cap). Empty: none.
  std::vector<GridLimitInterval> grid_limits;
};

// Source kFallback, stale, valid for one slot, with `reason` (after "grid lock until HH:MM; "
// in a locked slot).
Setpoints FrostSafeSetpoints(const HouseConfig& house, const FrostSafeInputs& in,
                             const std::string& reason);

}  // namespace heatmpc
