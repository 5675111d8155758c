#include "api/json_output.h"

#include "core/common/time.h"
#include "core/common/units.h"

namespace heatmpc::api {

using nlohmann::json;

json SetpointsJson(const HouseSnapshot& s, const HouseConfig& house) {
  const Setpoints& sp = s.setpoints;
  json valves = json::object();
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    valves[house.rooms[i].id] = i < sp.valves_open.size() && sp.valves_open[i];
  }
  json j = {
      {"time", FormatTime(sp.time_s)},
      {"valid_until", FormatTime(sp.valid_until_s)},
      {"heat_pump_on", sp.heat_pump_on},
      {"supply_temperature_c", CelsiusFromKelvin(sp.supply_temperature_k)},
      {"valves_open", valves},
      {"source", SetpointSourceName(sp.source)},
      {"reason", sp.reason.empty() ? json(nullptr) : json(sp.reason)},
      {"stale", sp.stale},
      {"computed_at", s.setpoints_computed_at_s == 0 ? json(nullptr)
                                                     : json(FormatTime(s.setpoints_computed_at_s))},
      {"solve_time_ms", sp.solve_time_ms},
      {"notes", s.notes}};
  return j;
}

json BudgetJson(const std::optional<BudgetPlan>& plan) {
  if (!plan) {
    return {{"computed_at", nullptr},
            {"time_step_s", 3600},
            {"points", json::array()},
            {"source", nullptr},
            {"reason", nullptr}};
  }
  json points = json::array();
  for (const BudgetPoint& p : plan->points) {
    points.push_back({{"time", FormatTime(p.time_s)},
                      {"heat_power_w", p.heat_power_w},
                      {"electric_power_w", p.electric_power_w},
                      {"grid_power_w", p.grid_power_w},
                      {"pv_power_w", p.pv_power_w},
                      {"heat_pump_on", p.heat_pump_on},
                      {"price_dkk_per_kwh", p.price_dkk_per_kwh},
                      {"mean_room_temperature_c", CelsiusFromKelvin(p.mean_room_temperature_k)},
                      {"mean_floor_temperature_c", CelsiusFromKelvin(p.mean_floor_temperature_k)}});
  }
  return {{"computed_at", FormatTime(plan->computed_at_s)},
          {"time_step_s", plan->time_step_s},
          {"points", points},
          {"total_cost_dkk", plan->total_cost_dkk},
          {"proven_optimal", plan->proven_optimal},
          {"solve_time_ms", plan->solve_time_ms},
          {"source", plan->source},
          {"reason", plan->reason.empty() ? json(nullptr) : json(plan->reason)}};
}

json StateJson(const HouseSnapshot& s, const HouseConfig& house) {
  json rooms = json::object();
  for (size_t i = 0; i < house.rooms.size() && i < s.estimates.size(); ++i) {
    const RoomEstimate& e = s.estimates[i];
    rooms[house.rooms[i].id] = {{"temperature_c", CelsiusFromKelvin(e.temperature_k)},
                                {"floor_temperature_c", CelsiusFromKelvin(e.floor_temperature_k)},
                                {"temperature_std_k", e.temperature_std_k}};
  }
  return {
      {"time", FormatTime(s.estimate_time_s)},
      {"rooms", rooms},
      {"mean_room_temperature_c", CelsiusFromKelvin(MeanRoomTemperatureK(house, s.estimates))},
      {"mean_floor_temperature_c", CelsiusFromKelvin(MeanFloorTemperatureK(house, s.estimates))}};
}

json ReferencesJson(const HouseSnapshot& s, const HouseConfig& house) {
  json rooms = json::object();
  for (size_t i = 0; i < house.rooms.size() && i < s.references_c.size(); ++i) {
    rooms[house.rooms[i].id] = s.references_c[i];
  }
  return {{"rooms", rooms}};
}

}  // namespace heatmpc::api
