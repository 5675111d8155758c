#include "core/house/house_sketch.h"

#include <cmath>
#include <set>

namespace heatmpc {
namespace {

Status Problem(const std::string& field, const std::string& message) {
  return InvalidArgument(message).WithField(field);
}

}  // namespace

StatusOr<HouseConfig> HouseFromSketch(const HouseConfig& reference, const HouseSketch& sketch) {
  if (sketch.rooms.empty()) return Problem("/sketch/rooms", "a house needs at least one room");
  const double reference_area_m2 = reference.TotalFloorAreaM2();
  if (!(reference_area_m2 > 0.0) || reference.rooms.empty()) {
    return Internal("the reference house has no floor area");
  }
  HouseConfig house = reference;
  house.id = sketch.id;
  house.name = sketch.name.empty() ? sketch.id : sketch.name;
  house.rooms.clear();
  house.inner_walls.clear();
  // Reference totals per square metre (and the area-weighted floor bias).
  RoomConfig per_m2;
  double bias_weighted = 0.0;
  for (const RoomConfig& r : reference.rooms) {
    per_m2.nominal_flow_kg_per_s += r.nominal_flow_kg_per_s / reference_area_m2;
    per_m2.floor_capacity_j_per_k += r.floor_capacity_j_per_k / reference_area_m2;
    per_m2.air_capacity_j_per_k += r.air_capacity_j_per_k / reference_area_m2;
    per_m2.solar_gain_w += r.solar_gain_w / reference_area_m2;
    per_m2.floor_conductance_w_per_k += r.floor_conductance_w_per_k / reference_area_m2;
    per_m2.ambient_conductance_w_per_k += r.ambient_conductance_w_per_k / reference_area_m2;
    bias_weighted += r.floor_bias * r.floor_area_m2;
  }
  std::set<std::string> ids;
  double area_m2 = 0.0;
  for (size_t i = 0; i < sketch.rooms.size(); ++i) {
    const RoomSketch& s = sketch.rooms[i];
    const std::string at = "/sketch/rooms/" + std::to_string(i);
    if (s.id.empty()) return Problem(at + "/id", "every room needs an id");
    if (!ids.insert(s.id).second) return Problem(at + "/id", "room id '" + s.id + "' is twice");
    if (!std::isfinite(s.floor_area_m2) || s.floor_area_m2 < 1.0 || s.floor_area_m2 > 1000.0) {
      return Problem(at + "/floor_area_m2", "must be 1-1000 m2");
    }
    RoomConfig r;
    r.id = s.id;
    r.name = s.name.empty() ? "Room " + s.id : s.name;
    r.floor = s.floor;
    r.floor_area_m2 = s.floor_area_m2;
    r.circuits = 1;
    const double a = s.floor_area_m2;
    r.nominal_flow_kg_per_s = per_m2.nominal_flow_kg_per_s * a;
    r.floor_capacity_j_per_k = per_m2.floor_capacity_j_per_k * a;
    r.air_capacity_j_per_k = per_m2.air_capacity_j_per_k * a;
    r.solar_gain_w = per_m2.solar_gain_w * a;
    r.floor_conductance_w_per_k = per_m2.floor_conductance_w_per_k * a;
    r.ambient_conductance_w_per_k = per_m2.ambient_conductance_w_per_k * a;
    r.floor_bias = bias_weighted / reference_area_m2;
    r.return_factor = 1.0;
    house.rooms.push_back(r);
    area_m2 += a;
  }
  double wall_mean_w_per_k = 0.0;
  for (const InnerWallConfig& w : reference.inner_walls) {
    wall_mean_w_per_k += w.conductance_w_per_k / static_cast<double>(reference.inner_walls.size());
  }
  std::set<std::pair<std::string, std::string>> walls;
  for (size_t i = 0; i < sketch.adjacent.size(); ++i) {
    const auto& [a, b] = sketch.adjacent[i];
    const std::string at = "/sketch/adjacent/" + std::to_string(i);
    if (!ids.count(a)) return Problem(at + "/0", "no room '" + a + "'");
    if (!ids.count(b)) return Problem(at + "/1", "no room '" + b + "'");
    if (a == b) return Problem(at + "/1", "a room does not touch itself");
    if (!walls.insert({std::min(a, b), std::max(a, b)}).second) {
      return Problem(at, "rooms '" + a + "' and '" + b + "' are listed twice");
    }
    house.inner_walls.push_back({static_cast<int>(i) + 1, a, b, wall_mean_w_per_k});
  }
  const double scale = area_m2 / reference_area_m2;
  house.single_zone.floor_capacity_j_per_k *= scale;
  house.single_zone.air_capacity_j_per_k *= scale;
  house.single_zone.solar_gain_w *= scale;
  house.single_zone.floor_conductance_w_per_k *= scale;
  house.single_zone.ambient_conductance_w_per_k *= scale;
  house.solar.pv_area_m2 = 0.0;  // unknown: no PV until the house file says so
  HeatPumpConfig& hp = house.heat_pump;
  if (sketch.electric_power_min_w) hp.electric_power_min_w = *sketch.electric_power_min_w;
  if (sketch.electric_power_max_w) hp.electric_power_max_w = *sketch.electric_power_max_w;
  if (sketch.supply_temperature_min_c)
    hp.supply_temperature_min_c = *sketch.supply_temperature_min_c;
  if (sketch.supply_temperature_max_c)
    hp.supply_temperature_max_c = *sketch.supply_temperature_max_c;
  for (const FieldProblem& p : ValidateHouse(house)) {
    // The only sketch fields a valid reference can make invalid are the heat pump's.
    std::string field = p.path;
    if (field.rfind("/heat_pump/", 0) == 0) field = "/sketch" + field;
    return Problem(field, p.message);
  }
  return house;
}

}  // namespace heatmpc
