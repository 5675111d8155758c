#include "service/wire_output.h"

#include "core/common/time.h"
#include "core/common/units.h"
#include "service/wire_actuation.h"
#include "service/wire_schedule.h"

namespace heatmpc::service {

using nlohmann::json;

json SetpointsJson(const HouseSnapshot& s, const HouseConfig& house, int64_t now_s) {
  const Setpoints sp = ServedSetpoints(s, house, now_s);
  json valves = json::object();
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    valves[house.rooms[i].id] = i < sp.valves_open.size() && sp.valves_open[i];
  }
  json j = {{"time", FormatTime(sp.time_s)},
            {"valid_until", FormatTime(sp.valid_until_s)},
            {"heat_pump_on", sp.heat_pump_on},
            {"supply_temperature_c", CelsiusForOutput(sp.supply_temperature_k)},
            {"valves_open", valves},
            {"source", SetpointSourceName(sp.source)},
            {"reason", sp.reason.empty() ? json(nullptr) : json(sp.reason)},
            {"stale", sp.stale},
            // Wall clock; a frost-safe setpoint judged stale at a read counts from when the
            // data went stale (the same for every read, so MQTT publishes it once).
            {"computed_at", sp.stale && !s.setpoints.stale
                                ? json(FormatTime(std::min(now_s, StaleAtReadFromWallS(s, house))))
                            : s.setpoints_computed_at_s == 0
                                ? json(nullptr)
                                : json(FormatTime(s.setpoints_computed_at_s))},
            {"solve_time_ms", sp.solve_time_ms},
            // Shadow mode (docs/identification.md): advice only, the house's own
            // thermostats act.
            {"advisory", s.advisory},
            // The excitation day's rotation of valve openings (docs/identification.md), not the
            // comfort MPC's choice.
            {"excitation", sp.source == SetpointSource::kExcitation},
            {"notes", s.notes}};
  json rooms = json::object();
  for (size_t i = 0; i < house.rooms.size() && i < s.rooms.size(); ++i) {
    const RoomStatus& r = s.rooms[i];
    if (r.comfort == RoomComfort::kUnknown) {
      rooms[house.rooms[i].id] = {{"comfort", "unknown"}};
      continue;
    }
    rooms[house.rooms[i].id] = {
        {"comfort", RoomComfortName(r.comfort)},
        {"temperature_c", CelsiusForOutput(r.temperature_k)},
        {"measured", r.measured},
        {"deviation_k", r.deviation_k},
        {"reason", r.reason.empty() ? json(nullptr) : json(r.reason)},
        {"until", r.until_s ? json(FormatTime(*r.until_s)) : json(nullptr)}};
  }
  j["rooms"] = rooms;
  j["following"] = FollowingJson(s.following);
  // The same decision in the commands of the house's actuation profile.
  j["actuation"] = ActuationJson(sp, house);
  return j;
}

json FollowingJson(const FollowingState& f) {
  json actuators = json::array();
  for (const ActuatorFollowing& a : f.actuators) {
    if (!a.not_following) continue;
    actuators.push_back(
        {{"actuator", a.actuator},
         {"since", a.mismatch_since_s ? json(FormatTime(*a.mismatch_since_s)) : json(nullptr)},
         {"mismatched_s", a.mismatch_s},
         {"reason", a.reason}});
  }
  return {{"status", AllFollowing(f) ? "following" : "not_following"}, {"actuators", actuators}};
}

json BudgetJson(const std::optional<BudgetPlan>& plan, int64_t computed_wall_s) {
  if (!plan) {
    return {{"computed_at", nullptr},  {"planned_at", nullptr}, {"time_step_s", 3600},
            {"points", json::array()}, {"source", nullptr},     {"reason", nullptr}};
  }
  json points = json::array();
  double energy_kwh = 0.0, heat_kwh = 0.0, grid_kwh = 0.0, on_hours = 0.0;
  for (const BudgetPoint& p : plan->points) {
    const double step_h = plan->time_step_s / 3600.0;
    energy_kwh += p.electric_power_w / 1000.0 * step_h;
    heat_kwh += p.heat_power_w / 1000.0 * step_h;
    grid_kwh += p.grid_power_w / 1000.0 * step_h;
    on_hours += p.heat_pump_on ? step_h : 0.0;
    json point = {{"time", FormatTime(p.time_s)},
                  {"heat_power_w", p.heat_power_w},
                  {"electric_power_w", p.electric_power_w},
                  {"grid_power_w", p.grid_power_w},
                  {"pv_power_w", p.pv_power_w},
                  {"heat_pump_on", p.heat_pump_on},
                  {"price_dkk_per_kwh", p.price_dkk_per_kwh},
                  {"mean_room_temperature_c", CelsiusForOutput(p.mean_room_temperature_k)},
                  {"mean_floor_temperature_c", CelsiusForOutput(p.mean_floor_temperature_k)}};
    if (!p.room_heat_power_w.empty()) point["room_heat_power_w"] = p.room_heat_power_w;
    point["export_power_w"] = p.export_power_w;
    point["export_price_dkk_per_kwh"] = p.export_price_dkk_per_kwh;
    points.push_back(std::move(point));
  }
  // computed_at is the wall clock, as the setpoints' is; planned_at the house time.
  return {{"computed_at", computed_wall_s ? json(FormatTime(computed_wall_s)) : json(nullptr)},
          {"planned_at", FormatTime(plan->computed_at_s)},
          {"time_step_s", plan->time_step_s},
          {"points", points},
          {"expected_cost_dkk", plan->energy_cost_dkk},
          {"total_cost_dkk", plan->energy_cost_dkk},
          {"export_income_dkk", plan->export_income_dkk},
          {"tracking_cost_dkk", plan->tracking_cost_dkk},
          {"energy_kwh", energy_kwh},
          {"heat_kwh", heat_kwh},
          {"grid_energy_kwh", grid_kwh},
          {"heat_pump_on_hours", on_hours},
          {"baseline_estimate",
           {{"energy_kwh", plan->baseline_energy_kwh},
            {"cost_dkk", plan->baseline_cost_dkk},
            {"description",
             "the planner's estimate of a thermostat over the same hours: the steady-state heat "
             "that holds the reference each hour, bought when needed at the plan's COP"}}},
          {"outcome", SolveOutcomeName(plan->outcome)},
          {"proven_optimal", plan->proven_optimal()},
          {"solve_time_ms", plan->solve_time_ms},
          {"source", plan->source},
          {"note", plan->note.empty() ? json(nullptr) : json(plan->note)},
          {"reason",
           plan->proven_optimal() ? json(nullptr) : json(SolveOutcomeMessage(plan->outcome))}};
}

json StateJson(const HouseSnapshot& s, const HouseConfig& house) {
  json rooms = json::object();
  for (size_t i = 0; i < house.rooms.size() && i < s.estimates.size(); ++i) {
    const RoomEstimate& e = s.estimates[i];
    rooms[house.rooms[i].id] = {{"temperature_c", CelsiusForOutput(e.temperature_k)},
                                {"floor_temperature_c", CelsiusForOutput(e.floor_temperature_k)},
                                {"temperature_std_k", e.temperature_std_k},
                                {"heat_disturbance_w", e.heat_disturbance_w}};
  }
  return {
      {"time", FormatTime(s.estimate_time_s)},
      // Null before any room temperature: the estimates are then the filter's start values,
      // not the house (Home Assistant shows the room sensors unknown).
      {"last_room_measurement",
       s.last_room_measurement_s > 0 ? json(FormatTime(s.last_room_measurement_s)) : json(nullptr)},
      {"rooms", rooms},
      {"mean_room_temperature_c", CelsiusForOutput(MeanRoomTemperatureK(house, s.estimates))},
      {"mean_floor_temperature_c", CelsiusForOutput(MeanFloorTemperatureK(house, s.estimates))}};
}

json ReferencesJson(const HouseSnapshot& s, const HouseConfig& house) {
  json rooms = json::object();
  for (size_t i = 0; i < house.rooms.size() && i < s.references_c.size(); ++i) {
    rooms[house.rooms[i].id] = s.references_c[i];
  }
  return {{"rooms", rooms}};
}

json ScheduleResourceJson(const HouseSnapshot& s, const HouseConfig& house) {
  json out = ScheduleJson(s.schedule, house);
  out["time_zone"] = "Europe/Copenhagen";
  out["away"] = s.schedule.away ? AwayJson(*s.schedule.away, house) : json(nullptr);
  return out;
}

json KpisJson(const Kpis& k, const HouseConfig& house) {
  const bool rooms_known = k.room_known_hours > 0.0, energy_known = k.energy_known_hours > 0.0;
  auto room_figure = [&](double v) { return rooms_known ? json(v) : json(nullptr); };
  auto energy_figure = [&](double v) { return energy_known ? json(v) : json(nullptr); };
  json rooms = json::object();
  for (size_t i = 0; i < house.rooms.size() && i < k.discomfort_kh_per_room.size(); ++i) {
    rooms[house.rooms[i].id] = {
        {"discomfort_kh", room_figure(k.discomfort_kh_per_room[i])},
        {"discomfort_cold_kh", room_figure(k.discomfort_cold_kh_per_room[i])},
        {"discomfort_warm_kh", room_figure(k.discomfort_warm_kh_per_room[i])}};
  }
  const bool has_worst =
      rooms_known && k.worst_room >= 0 && k.worst_room < static_cast<int>(house.rooms.size());
  // What the commissioned thermostat would have cost over the hours it could be estimated
  // (docs/kpis.md, "The thermostat estimate"); null when no hour was.
  json thermostat = nullptr;
  if (k.thermostat_estimate_known_hours > 0.0) {
    thermostat = {{"method", "steady_state"},
                  {"energy_kwh", k.thermostat_estimate_energy_kwh},
                  {"grid_energy_kwh", k.thermostat_estimate_grid_energy_kwh},
                  {"cost_dkk", k.thermostat_estimate_cost_dkk},
                  {"known_hours", k.thermostat_estimate_known_hours},
                  {"cost_same_hours_dkk", k.cost_while_estimated_dkk},
                  {"savings_dkk", k.thermostat_estimate_cost_dkk - k.cost_while_estimated_dkk}};
  }
  return {
      {"comfort_rms_k", room_figure(k.comfort_rms_k)},
      {"comfort_rms_mean_k", room_figure(k.comfort_rms_mean_k)},
      {"discomfort_kh", room_figure(k.discomfort_kh)},
      {"discomfort_cold_kh", room_figure(k.discomfort_cold_kh)},
      {"discomfort_warm_kh", room_figure(k.discomfort_warm_kh)},
      {"discomfort_kh_mean_room", room_figure(k.discomfort_kh_mean_room)},
      {"discomfort_kh_worst_room", room_figure(k.discomfort_kh_worst_room)},
      {"worst_room", has_worst ? json(house.rooms[k.worst_room].id) : json(nullptr)},
      {"rooms", rooms},
      {"energy_kwh", energy_figure(k.energy_kwh)},
      {"grid_energy_kwh", energy_figure(k.grid_energy_kwh)},
      {"cost_dkk", energy_figure(k.cost_dkk)},
      // PV sent to the grid and what it earned: null without an export rule or PV data.
      {"export_energy_kwh", k.export_known_hours > 0.0 ? json(k.export_energy_kwh) : json(nullptr)},
      {"export_income_dkk", k.export_known_hours > 0.0 ? json(k.export_income_dkk) : json(nullptr)},
      {"heat_kwh", k.heat_known_hours > 0.0 ? json(k.heat_kwh) : json(nullptr)},
      {"pv_kwh", k.pv_known_hours > 0.0 ? json(k.pv_kwh) : json(nullptr)},
      {"control_steps", k.control_steps},
      {"fallback_steps", k.fallback_steps},
      // Starts are read off the electric power: unknown without it.
      {"compressor_starts", energy_figure(static_cast<double>(k.compressor_starts))},
      {"low_load_stops", k.low_load_stops_counted ? json(k.low_load_stops) : json(nullptr)},
      {"hours", k.hours},
      {"room_known_hours", k.room_known_hours},
      {"energy_known_hours", k.energy_known_hours},
      {"heat_known_hours", k.heat_known_hours},
      {"pv_known_hours", k.pv_known_hours},
      {"thermostat_estimate", thermostat},
      {"comfort_band_k", k.band_k}};
}

json MeasurementToJson(const Measurement& m, const HouseConfig& house) {
  json j = {{"time", FormatTime(m.time_s)}};
  json rooms = json::object(), valves = json::object();
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    if (i < m.room_temperature_k.size() && m.room_temperature_k[i]) {
      rooms[house.rooms[i].id] = CelsiusForOutput(*m.room_temperature_k[i]);
    }
    if (i < m.valves_open.size() && m.valves_open[i]) valves[house.rooms[i].id] = *m.valves_open[i];
  }
  if (!rooms.empty()) j["room_temperatures_c"] = rooms;
  if (!valves.empty()) j["valves_open"] = valves;
  if (m.outdoor_temperature_k)
    j["outdoor_temperature_c"] = CelsiusForOutput(*m.outdoor_temperature_k);
  if (m.solar_irradiance_w_m2) j["solar_irradiance_w_m2"] = *m.solar_irradiance_w_m2;
  if (m.supply_temperature_k) j["supply_temperature_c"] = CelsiusForOutput(*m.supply_temperature_k);
  if (m.return_temperature_k) j["return_temperature_c"] = CelsiusForOutput(*m.return_temperature_k);
  if (m.heat_pump_electric_power_w) j["heat_pump_electric_power_w"] = *m.heat_pump_electric_power_w;
  if (m.pv_power_w) j["pv_power_w"] = *m.pv_power_w;
  return j;
}

}  // namespace heatmpc::service
