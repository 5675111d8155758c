#pragma once
// Seeded random comfort-MPC instances and random RC houses, shared by the tests and by
// "heatmpc bench comfort". Ranges follow the thesis's parameters (Tables 3.3-3.4) and the
// operating points a Danish winter produces.
//
// Thread-safety: pure functions of their arguments.

#include <cstdint>

#include "core/control/comfort_mpc.h"
#include "core/house/house.h"

namespace heatmpc {

// A random instance for `mpc`'s house: floors 20-27 C, rooms 0-2 K below their floor,
// references 19-23 C, ambient -10..8 C, solar 0-0.5, heat budget 0-4 kW per quarter.
ComfortMpcInputs MakeRandomComfortInputs(const ComfortMpc& mpc, uint64_t seed);

// `base` with its rooms and walls replaced by `rooms` random rooms (parameters drawn from
// the ranges of Table 3.3) joined in a chain plus random extra walls (Table 3.4 range).
HouseConfig MakeRandomRcHouse(const HouseConfig& base, int rooms, uint64_t seed);

}  // namespace heatmpc
