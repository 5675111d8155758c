#pragma once
// A new house from what its owner knows (docs/identification.md, "A new house"): its rooms
// with their floor areas, which rooms touch, and the heat pump's limits. Every model
// parameter is a guess scaled from a reference house (the default, the thesis's BK2020) by
// floor area, to be learnt from the house's own history (core/identification) while it runs
// in shadow mode.
//
// Thread-safety: a free function on plain values.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/common/status.h"
#include "core/house/house.h"

namespace heatmpc {

struct RoomSketch {
  std::string id;  // unique, e.g. "0.1"
  std::string name;
  int floor = 0;
  double floor_area_m2 = 0.0;
};

struct HouseSketch {
  std::string id, name;
  std::vector<RoomSketch> rooms;
  std::vector<std::pair<std::string, std::string>> adjacent;  // rooms sharing an inner wall
  // The heat pump's limits; absent: the reference house's.
  std::optional<double> electric_power_min_w, electric_power_max_w;
  std::optional<double> supply_temperature_min_c, supply_temperature_max_c;
};

// Per room: C_f, C_r, s, U_f, U_a and the nominal flow are the reference house's totals per
// square metre times the room's area; b is the reference's area-weighted mean; a = 1. Each
// inner wall gets the reference's mean wall conductance. The single-zone model is the
// reference's scaled by total floor area. Everything else (comfort, tuning, MPC settings)
// is the reference's. Problems name the sketch field (JSON pointer under /sketch); the
// result passes ValidateHouse.
StatusOr<HouseConfig> HouseFromSketch(const HouseConfig& reference, const HouseSketch& sketch);

}  // namespace heatmpc
