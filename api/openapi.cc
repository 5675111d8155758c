#include "api/openapi.h"

#include "api/handlers_automation.h"

namespace heatmpc::api {
namespace {

using nlohmann::json;

json Ref(const std::string& name) { return {{"$ref", "#/components/schemas/" + name}}; }
json Num(const std::string& description) {
  return {{"type", "number"}, {"description", description}};
}
json Int(const std::string& description) {
  return {{"type", "integer"}, {"description", description}};
}
json Bool(const std::string& description) {
  return {{"type", "boolean"}, {"description", description}};
}
json Str(const std::string& description) {
  return {{"type", "string"}, {"description", description}};
}
json Time(const std::string& description) {
  return {{"type", "string"},
          {"format", "date-time"},
          {"description",
           description + " (ISO-8601; UTC with Z on output, offsets accepted on input)"}};
}
json NullableTime(const std::string& description) {
  json t = Time(description);
  t["nullable"] = true;
  return t;
}
json Obj(json properties, json required = json::array()) {
  json o = {{"type", "object"}, {"properties", std::move(properties)}};
  if (!required.empty()) o["required"] = std::move(required);
  return o;
}
json MapOf(json value, const std::string& description) {
  return {
      {"type", "object"}, {"additionalProperties", std::move(value)}, {"description", description}};
}
json Array(json items) { return {{"type", "array"}, {"items", std::move(items)}}; }

json ErrorRef(const std::string& description) {
  return {{"description", description},
          {"content", {{"application/json", {{"schema", Ref("Error")}}}}}};
}

// 503 overloaded: too many control steps wait (docs/service.md, "Overload").
json OverloadedRef() {
  json r = ErrorRef(
      "overloaded: --max-queued-steps control steps already wait for a solver; nothing was "
      "stored; send the request again after Retry-After seconds (code overloaded)");
  r["headers"]["Retry-After"] = {
      {"description", "seconds to wait before sending the request again"},
      {"schema", {{"type", "integer"}, {"minimum", 1}}}};
  return r;
}

json Ok(const std::string& description, json schema, const std::string& type = "application/json") {
  return {{"description", description}, {"content", {{type, {{"schema", std::move(schema)}}}}}};
}

json HouseParam() {
  return {{"name", "house"},
          {"in", "path"},
          {"required", true},
          {"schema", {{"type", "string"}}},
          {"description", "house id, e.g. default"}};
}
json QueryParam(const std::string& name, const std::string& description, bool required = false) {
  return {{"name", name},
          {"in", "query"},
          {"required", required},
          {"schema", {{"type", "string"}}},
          {"description", description}};
}

json Body(json schema) {
  return {{"required", true}, {"content", {{"application/json", {{"schema", std::move(schema)}}}}}};
}

// Errors every request may meet, plus the ones a route adds.
json Responses(json ok_responses, bool write, bool house, bool body) {
  json r = std::move(ok_responses);
  r["500"] = ErrorRef("internal or storage error");
  if (house)
    r["404"] = ErrorRef("unknown house (or path)");
  else
    r["404"] = ErrorRef("unknown path");
  r["405"] = ErrorRef("method not allowed on this path");
  if (write) {
    r["507"] = ErrorRef(
        "code storage_full: the database is full (disk or page limit); nothing of the request "
        "was stored, setpoint reads keep serving the last stored setpoints; send it again "
        "once space is freed (no restart needed)");
  }
  r["401"] =
      ErrorRef(write ? "missing or wrong bearer token (writes always need the write token)"
                     : "missing or wrong bearer token (only when a read token is configured)");
  if (body) {
    r["400"] = ErrorRef("malformed JSON (NaN and Infinity are not JSON)");
    r["413"] = ErrorRef(
        "body larger than the configured limit (default 1 MiB), or too many "
        "samples/points in one request");
    r["415"] = ErrorRef("Content-Type is not application/json");
    r["422"] = ErrorRef(
        "well-formed but invalid: wrong type, NaN, out of physical range, unknown "
        "room or field, time far in the future or before the stored horizon; "
        "`field` is the JSON pointer to blame");
  }
  return r;
}

json Op(const std::string& summary, json responses, json parameters = json::array(),
        json body = nullptr, bool write = false) {
  json op = {{"summary", summary}, {"responses", std::move(responses)}};
  if (!parameters.empty()) op["parameters"] = std::move(parameters);
  if (!body.is_null()) op["requestBody"] = std::move(body);
  if (write) op["security"] = json::array({{{"bearer", json::array()}}});
  return op;
}

json Schemas() {
  json s;
  s["Error"] = Obj({{"error", Obj({{"code", Str("machine-readable code, e.g. unknown_room")},
                                   {"message", Str("what is wrong, for people")},
                                   {"field",
                                    {{"type", "string"},
                                     {"nullable", true},
                                     {"description",
                                      "JSON pointer into the request (or the query parameter name) "
                                      "when one field is to blame"}}}},
                                  {"code", "message", "field"})}},
                   {"error"});
  s["Health"] = Obj({{"status", Str("ok")},
                     {"version", Str("server version")},
                     {"uptime_s", Int("seconds since start")}});
  s["HouseSummary"] =
      Obj({{"id", Str("house id")}, {"name", Str("name")}, {"rooms", Array(Str("room id"))}});
  s["HouseFile"] = {
      {"type", "object"},
      {"description",
       "a house file (docs/house-file.md): id, name, rooms (names, floor_area_m2, capacities, "
       "conductances), inner_walls, single_zone, heat_pump, comfort, solar, ekf, kf, comfort_mpc, "
       "flex_mpc; every field carries its unit in its name"},
      {"required", json::array({"id", "rooms"})}};
  s["HouseDetail"] = {
      {"allOf",
       json::array(
           {Ref("HouseFile"),
            Obj({{"status",
                  Obj({{"last_step", NullableTime("start of the last slot stepped")},
                       {"last_measurement", NullableTime("newest sample stored")},
                       {"setpoint_source", Str("source of the current setpoints")},
                       {"stale", Bool("setpoints are stale (no recent measurements)")},
                       {"has_plan", Bool("an hourly plan exists")},
                       {"steps_run_since_start", Int("control steps since the server started")},
                       {"storage_error",
                        {{"type", "string"},
                         {"nullable", true},
                         {"description",
                          "why the house's last sample or step could not be stored "
                          "(e.g. the database is full); null once a write succeeds"}}}})}})})}};
  s["References"] = Obj(
      {{"rooms",
        MapOf(Num("reference temperature, C; within the house's comfort range (default 15-28 C)"),
              "room id -> reference_c")}},
      {"rooms"});
  // Reference schedules (docs/schedules.md).
  s["SwitchPoint"] =
      Obj({{"days", Array({{"type", "string"},
                           {"enum", json::array({"mon", "tue", "wed", "thu", "fri", "sat", "sun"})},
                           {"description", "weekday (distinct, at least one)"}})},
           {"time",
            {{"type", "string"},
             {"pattern", "^([01][0-9]|2[0-3]):[0-5][0-9]$"},
             {"description", "local time of day (Europe/Copenhagen), HH:MM"}}},
           {"reference_c", Num("the room's reference from then until the next switch point, C; "
                               "within the house's comfort range")}},
          {"days", "time", "reference_c"});
  s["SwitchPoint"]["additionalProperties"] = false;
  s["Schedule"] = Obj(
      {{"rooms", MapOf(Array(Ref("SwitchPoint")),
                       "room id -> weekly switch points (at most 700; no two on one day at one "
                       "time); a room left out has no schedule and keeps its manual reference")}},
      {"rooms"});
  s["Schedule"]["additionalProperties"] = false;
  s["Away"] = Obj({{"until", Time("the override ends here; after the house's clock")},
                   {"reference_c", Num("reference while away, C; within the comfort range")},
                   {"rooms", Array(Str("room id (distinct); absent: every room"))}},
                  {"until", "reference_c"});
  s["Away"]["additionalProperties"] = false;
  s["ScheduleResource"] =
      Obj({{"time_zone", Str("the time zone of the switch points' times: Europe/Copenhagen (CET, "
                             "CEST from the last Sunday of March to the last Sunday of October)")},
           {"rooms", MapOf(Array(Ref("SwitchPoint")), "room id -> weekly switch points")},
           {"away",
            {{"oneOf", json::array({Ref("Away"), {{"type", "null"}}})},
             {"description", "the away override as set (also after it ended), or null"}}}},
          {"time_zone", "rooms", "away"});
  s["Sample"] =
      Obj({{"time", Time("sample time")},
           {"room_temperatures_c", MapOf(Num("room air temperature, C (-30..60)"), "room id -> C")},
           {"outdoor_temperature_c", Num("outdoor temperature, C (-60..60)")},
           {"solar_irradiance_w_m2", Num("global horizontal irradiance, W/m2 (0..1500)")},
           {"supply_temperature_c", Num("heat-pump supply temperature, C (-10..95)")},
           {"return_temperature_c", Num("return temperature, C (-10..95)")},
           {"heat_pump_electric_power_w", Num("heat-pump electric power, W (0..50000)")},
           {"pv_power_w", Num("PV power, W (0..100000)")},
           {"valves_open", MapOf(Bool("valve open"), "room id -> open")}},
          {"time"});
  s["Sample"]["additionalProperties"] = false;
  s["Measurements"] = {
      {"oneOf",
       json::array(
           {Ref("Sample"),
            Obj({{"samples",
                  {{"type", "array"},
                   {"items", Ref("Sample")},
                   {"maxItems", 1000},
                   {"description", "at most max_samples_per_request (default 1000) samples"}}}},
                {"samples"})})}};
  s["MeasurementsAccepted"] = Obj(
      {{"accepted", Int("samples stored (a repeated time is merged into the stored sample)")},
       {"control_steps_run", Int("control steps run because a sample opened a new 15-minute slot")},
       {"ignored", Array(Str("JSON pointer of a field sent as null, \"unavailable\" or "
                             "\"unknown\": left out, the rest of its sample stored"))},
       {"warnings", Array(Str("what the client should know, e.g. a sample older than the "
                              "house's last control step could not step"))}});
  s["WeatherForecast"] =
      Obj({{"issued_at", Time("when the forecast was issued (default: received)")},
           {"points", Array(Obj({{"time", Time("point time")},
                                 {"outdoor_temperature_c", Num("C")},
                                 {"solar_irradiance_w_m2", Num("W/m2, default 0")}},
                                {"time", "outdoor_temperature_c"}))}},
          {"points"});
  s["PriceForecast"] = Obj({{"issued_at", Time("when issued")},
                            {"points", Array(Obj({{"time", Time("start of the hour")},
                                                  {"price_dkk_per_kwh", Num("DKK/kWh (-20..200)")}},
                                                 {"time", "price_dkk_per_kwh"}))}},
                           {"points"});
  s["PvForecast"] = Obj(
      {{"issued_at", Time("when issued")},
       {"points", Array(Obj({{"time", Time("point time")}, {"pv_power_w", Num("W (0..100000)")}},
                            {"time", "pv_power_w"}))}},
      {"points"});
  s["ForecastAccepted"] =
      Obj({{"accepted", Int("points stored")},
           {"replaced_from", Time("stored points from here on were replaced")}});
  s["Setpoints"] = Obj(
      {{"time", Time("start of the slot")},
       {"valid_until", Time("end of the slot")},
       {"heat_pump_on", Bool("heat pump on")},
       {"supply_temperature_c", Num("supply temperature, C")},
       {"valves_open", MapOf(Bool("open"), "room id -> valve open")},
       {"source",
        {{"type", "string"},
         {"enum", json::array({"initial", "comfort_mpc", "flex_off", "fallback", "rule_based",
                               "excitation"})},
         {"description",
          "initial: nothing computed yet; comfort_mpc; flex_off: the plan has the heat pump off; "
          "fallback: rule-based because the MPC could not be used (see reason); excitation: an "
          "excitation day's rotation of valve openings (POST .../model/excitation)"}}},
       {"reason",
        {{"type", "string"},
         {"nullable", true},
         {"description", "why a fallback or stale setpoint was issued"}}},
       {"stale", Bool("no recent measurements: frost-safe heating")},
       {"computed_at", NullableTime("wall-clock time the step ran")},
       {"solve_time_ms", Num("time the MPC solvers took in the step that issued these, ms")},
       {"advisory",
        Bool("shadow mode (PUT .../mode): the setpoints are advice, the house's own thermostats "
             "act (docs/identification.md)")},
       {"excitation",
        Bool("an excitation day is under way (POST .../model/excitation): the valves follow its "
             "rotation (each room 3 h open, 3 h closed, one after another) inside the comfort "
             "band, not the comfort MPC (docs/identification.md)")},
       {"rooms",
        MapOf(Obj({{"comfort",
                    {{"type", "string"},
                     {"enum", json::array({"unknown", "cold", "ok", "warm"})},
                     {"description",
                      "the room against [reference - comfort.band_cold_k, reference + "
                      "comfort.band_warm_k]"}}},
                   {"temperature_c", Num("measured in this step's sample, else the estimate, C")},
                   {"measured", Bool("temperature_c was measured (not estimated)")},
                   {"deviation_k", Num("temperature minus reference, K")},
                   {"reason",
                    {{"type", "string"},
                     {"nullable", true},
                     {"description",
                      "what the setpoints do about a cold or warm "
                      "room; null when ok"}}},
                   {"until", NullableTime("when what the reason describes ends (the plan's next "
                                          "heat-pump hour, the end of the minimum off-time); "
                                          "null when it has no known end")}}),
              "room id -> how the room is doing after the step, and why")},
       {"notes", Array(Str("e.g. forecast extended by persistence"))},
       {"following",
        Obj({{"status",
              {{"type", "string"},
               {"enum", json::array({"following", "not_following"})},
               {"description",
                "not_following: an actuator's reported state has differed from its command "
                "for actuation.following.not_following_after_s (a valve: in all, since it "
                "last moved; docs/installation.md)"}}},
             {"actuators",
              Array(Obj(
                  {{"actuator", Str("valve:<room id>, supply or heat_pump")},
                   {"since", NullableTime("house time the mismatch began")},
                   {"mismatched_s",
                    Num("s told otherwise since then (a valve: the slots added up, as a valve "
                        "stuck closed agrees with every closed command; only a move clears "
                        "it)")},
                   {"reason", Str("what was seen against what was commanded, e.g. "
                                  "\"supply 27.8 C for 90 min, commanded 33.0 C: ...\"")}}))}})},
       {"actuation", Ref("Actuation")}});
  // The setpoints in the commands of the house's actuation profile (service/wire_actuation.h,
  // docs/home-automation.md "Actuation"); a part the control loop did not fill is the default
  // profile's, derived from the plain setpoints.
  auto profile = [](const char* name, const char* description) {
    return json{{"type", "string"}, {"enum", json::array({name})}, {"description", description}};
  };
  s["Actuation"] = Obj(
      {{"heat_pump",
        {{"oneOf",
          json::array(
              {Obj({{"profile", profile("supply_setpoint", "the supply temperature itself")},
                    {"on", Bool("heat pump enabled")},
                    {"supply_temperature_c", Num("supply temperature setpoint, C")}},
                   {"profile", "on", "supply_temperature_c"}),
               Obj({{"profile",
                     profile("heating_curve_offset", "an offset on the pump's own heating curve")},
                    {"offset_k", Num("offset, K (a multiple of the house file's offset_step_k)")},
                    {"curve_supply_c",
                     {{"type", "number"},
                      {"nullable", true},
                      {"description", "the supply the shifted curve gives now, C"}}}},
                   {"profile", "offset_k"}),
               Obj({{"profile", profile("sg_ready", "the two SG-Ready relays")},
                    {"state", Int("SG-Ready state 1-4 (1 lock, 2 normal, 3 recommended on, 4 "
                                  "forced on)")},
                    {"relay_1", Bool("relay 1 closed (state 1: 1:0, 2: 0:0, 3: 0:1, 4: 1:1)")},
                    {"relay_2", Bool("relay 2 closed")}},
                   {"profile", "state", "relay_1", "relay_2"}),
               Obj({{"profile", profile("enable_relay", "an enable relay, the pump on its curve")},
                    {"on", Bool("enable relay closed")}},
                   {"profile", "on"})})}}},
       {"valves",
        {{"oneOf",
          json::array({Obj({{"profile", profile("relays", "one on/off output per room circuit")},
                            {"rooms", MapOf(Obj({{"on", Bool("relay on (valve open)")}},
                                                json::array({"on"})),
                                            "room id -> relay")}},
                           {"profile", "rooms"}),
                       Obj({{"profile", profile("room_thermostats", "the room's own thermostat")},
                            {"rooms", MapOf(Obj({{"target_c", Num("thermostat target, C")}},
                                                json::array({"target_c"})),
                                            "room id -> thermostat target")}},
                           {"profile", "rooms"})})}}}},
      {"heat_pump", "valves"});
  s["GridLimitInterval"] =
      Obj({{"from", Time("start")},
           {"to", Time("end (after from)")},
           {"lock", Bool("true: no compressor operation (EVU lock); give this or a cap")},
           {"electric_power_max_w", Num("cap on the heat pump's electric power, W, (0, 100000]")}},
          {"from", "to"});
  s["GridLimits"] = Obj({{"intervals", Array(Ref("GridLimitInterval"))}}, {"intervals"});
  s["GridLimitsResource"] =
      Obj({{"pushed", Array(Ref("GridLimitInterval"))},
           {"in_force_next_48h", Array(Ref("GridLimitInterval"))},
           {"from", NullableTime("the house's clock the 48 h start from (null: no data yet)")},
           {"max_locks_per_day", Int("the house file's grid_limits.max_locks_per_day")}});
  s["BudgetPoint"] = Obj({{"time", Time("start of the hour")},
                          {"heat_power_w", Num("planned heat, W")},
                          {"electric_power_w", Num("planned electric power, W")},
                          {"grid_power_w", Num("from the grid, W")},
                          {"pv_power_w", Num("PV used by the heat pump, W")},
                          {"heat_pump_on", Bool("planned on")},
                          {"price_dkk_per_kwh", Num("price, DKK/kWh")},
                          {"export_power_w", Num("PV the heat pump leaves for the grid, W")},
                          {"export_price_dkk_per_kwh",
                           Num("what that earns, DKK/kWh (the house's export rule; 0 without)")},
                          {"mean_room_temperature_c", Num("predicted, C")},
                          {"mean_floor_temperature_c", Num("predicted, C")},
                          {"room_heat_power_w", [] {
                             json a = Array(Num("W"));
                             a["description"] =
                                 "the per-room plan's heat into each room's floor, W, in the "
                                 "house's room order (only in a plan whose source is room_plan)";
                             return a;
                           }()}});
  s["Budget"] = Obj(
      {{"computed_at", NullableTime("wall-clock time the plan was computed (as the setpoints' "
                                    "computed_at); null when not known")},
       {"planned_at", NullableTime("house time of the control step that computed the plan")},
       {"time_step_s", Num("s, 3600")},
       {"points", Array(Ref("BudgetPoint"))},
       {"expected_cost_dkk", Num("what the plan's grid energy costs at the forecast prices, DKK")},
       {"export_income_dkk",
        Num("what the plan's PV exports earn at the export prices, DKK (0 without an export "
            "rule)")},
       {"total_cost_dkk", Num("the same as expected_cost_dkk (kept for older clients)")},
       {"tracking_cost_dkk", Num("the plan's comfort term in the flex MPC's objective, DKK")},
       {"energy_kwh", Num("planned heat-pump electric energy over the horizon, kWh")},
       {"heat_kwh", Num("planned heat over the horizon, kWh")},
       {"grid_energy_kwh", Num("planned energy from the grid over the horizon, kWh")},
       {"heat_pump_on_hours", Num("hours the plan has the heat pump on")},
       {"baseline_estimate",
        Obj({{"energy_kwh", Num("electric energy a thermostat would use, kWh")},
             {"cost_dkk", Num("what that costs at the forecast prices, DKK")},
             {"description", Str("how the estimate is made")}})},
       {"outcome",
        {{"type", "string"},
         {"enum", json::array({"optimal", "budget_reached", "not_converged"})},
         {"description",
          "how the flex MPC's solve ended; every outcome carries "
          "a usable plan"}}},
       {"proven_optimal", Bool("outcome is optimal")},
       {"solve_time_ms", Num("ms")},
       {"source",
        {{"type", "string"},
         {"nullable", true},
         {"description",
          "the planner: flex_mpc (the mean room, single-zone model) or room_plan (every room, "
          "flex_mpc.upper_layer per_room, or auto with an sg_ready or enable_relay heat pump)"}}},
       {"note",
        {{"type", "string"},
         {"nullable", true},
         {"description",
          "how the plan was made when people should know, e.g. a per-room plan "
          "that fell back to the mean room's and why; null otherwise"}}},
       {"reason",
        {{"type", "string"},
         {"nullable", true},
         {"description", "why the plan is not proven optimal; null when it is"}}}});
  s["State"] =
      Obj({{"time", Time("time of the estimate")},
           {"last_room_measurement",
            NullableTime("newest room temperature the estimate has seen; null: none yet, "
                         "the estimates are the filter's start values")},
           {"rooms",
            MapOf(Obj({{"temperature_c", Num("estimated room air, C")},
                       {"floor_temperature_c", Num("estimated floor, C")},
                       {"temperature_std_k", Num("standard deviation of the room estimate, K")},
                       {"heat_disturbance_w",
                        Num("heat the estimator finds entering the room beyond what the model "
                            "explains, W (negative: the room gets less heat than modelled; 0 when "
                            "the house file does not estimate disturbances; "
                            "docs/comfort-every-room.md)")}}),
                  "room id -> estimate")},
           {"mean_room_temperature_c", Num("area-weighted mean, C")},
           {"mean_floor_temperature_c", Num("area-weighted mean, C")}});
  s["StepRequest"] = Obj({{"time", Time("any time inside the slot to step")}}, {"time"});
  s["History"] =
      Obj({{"series",
            MapOf(Array({{"type", "array"},
                         {"description", "[time (ISO-8601 UTC), value in the series' unit]"},
                         {"items",
                          {{"oneOf", json::array({{{"type", "string"}}, {{"type", "number"}}})}}}}),
                  "series name -> points; the unit is the name's suffix (_c, _w, _w_m2, "
                  "_dkk_per_kwh, _ms; valve_open/heat_pump_on are 0/1)")}});
  s["SeriesNames"] =
      Obj({{"series", Array(Str("series name, e.g. room_temperature_c.0.1, "
                                "setpoint_supply_temperature_c, forecast.price_dkk_per_kwh"))},
           {"catalogue",
            Array(Obj(
                {{"name", Str("series name")},
                 {"unit", Str("C, K, W, W/m2, DKK/kWh, ms, on/off (0/1) or count")},
                 {"quantity", Str("temperature, power, price, irradiance, state, count, duration")},
                 {"label", Str("what it is, for people, with the room's name")},
                 {"room",
                  {{"type", "string"},
                   {"nullable", true},
                   {"description",
                    "room id of a "
                    "per-room series"}}},
                 {"origin", Str("measured (posted samples), derived (from one sample), "
                                "control_step (written by each step) or forecast")},
                 {"description", Str("how the series is made")},
                 {"held", Bool("a value holds until the next one (setpoints, states, prices): "
                               "draw as steps")},
                 {"advanced", Bool("diagnostic; dashboards show it only when asked")},
                 {"hold_s", Num("how long one point counts for, s: a longer pause between "
                                "points is a gap (no data) for charts and the KPIs")}}))}});
  auto nullable = [](json schema) {
    schema["nullable"] = true;
    return schema;
  };
  const std::string no_rooms = "; null when the window has no room data";
  const std::string no_power = "; null when the window has no electric power data";
  s["Kpis"] = Obj(
      {{"from", Time("window start")},
       {"to", Time("window end")},
       {"comfort_rms_k",
        nullable(Num("RMS over rooms and time of measured room temperature minus the reference "
                     "in force, K" +
                     no_rooms))},
       {"comfort_rms_mean_k",
        nullable(Num("RMS over time of the area-weighted mean room temperature minus the mean "
                     "reference (thesis eq. 10.1), K" +
                     no_rooms))},
       {"discomfort_kh", nullable(Num("as in BOPTEST: time integral of the deviation outside the "
                                      "comfort band (reference +- comfort_band_k), summed over "
                                      "rooms, K h" +
                                      no_rooms))},
       {"discomfort_cold_kh", nullable(Num("the part below the band, K h" + no_rooms))},
       {"discomfort_warm_kh", nullable(Num("the part above the band, K h" + no_rooms))},
       {"discomfort_kh_mean_room", nullable(Num("mean over rooms, K h" + no_rooms))},
       {"discomfort_kh_worst_room", nullable(Num("the worst room's, K h" + no_rooms))},
       {"worst_room", nullable(Str("id of the worst room" + no_rooms))},
       {"rooms", MapOf(Obj({{"discomfort_kh", nullable(Num("K h"))},
                            {"discomfort_cold_kh", nullable(Num("K h"))},
                            {"discomfort_warm_kh", nullable(Num("K h"))}}),
                       "room id -> its discomfort")},
       {"energy_kwh", nullable(Num("heat-pump electric energy, kWh" + no_power))},
       {"grid_energy_kwh", nullable(Num("integral of max(0, electric - PV), kWh" + no_power))},
       {"cost_dkk", nullable(Num("grid energy times the price in force, DKK" + no_power))},
       {"export_energy_kwh",
        nullable(Num("PV sent to the grid, max(0, PV - electric), kWh; null without an export "
                     "rule (tariffs.export_rule) or PV data"))},
       {"export_income_dkk",
        nullable(Num("what it earned at the export price in force, DKK; null as above"))},
       {"heat_kwh", nullable(Num("delivered heat (from supply, return and valves), kWh; null "
                                 "when the window has no delivered heat"))},
       {"pv_kwh", nullable(Num("PV energy reported, kWh; null when the window has no PV data"))},
       {"control_steps", Int("control steps in the window")},
       {"fallback_steps", Int("control steps that issued a fallback setpoint")},
       {"compressor_starts", nullable(Int("rises of the electric power above zero between "
                                          "samples" +
                                          no_power))},
       {"low_load_stops", nullable(Int("stops of the compressor at low load; known only to "
                                       "simulations, null for measured data"))},
       {"hours", Num("length of the window, h")},
       {"room_known_hours", Num("room-hours with a temperature and a reference known")},
       {"energy_known_hours", Num("hours with the electric power known")},
       {"heat_known_hours", Num("hours with the delivered heat known")},
       {"pv_known_hours", Num("hours with the PV power known")},
       {"thermostat_estimate",
        nullable(
            Obj({{"method", Str("steady_state: the heat the house file needs to hold the mean "
                                "reference, at the commissioned heating curve's COP "
                                "(docs/kpis.md, \"The thermostat estimate\")")},
                 {"energy_kwh", Num("electricity the thermostat would have drawn, kWh")},
                 {"grid_energy_kwh", Num("its grid import, max(0, electric - PV), kWh")},
                 {"cost_dkk", Num("its grid import times the price in force, DKK")},
                 {"known_hours", Num("hours estimated: the outdoor temperature (measured or "
                                     "forecast), every reference and the electric power known")},
                 {"cost_same_hours_dkk", Num("the measured cost over the same hours, DKK")},
                 {"savings_dkk", Num("cost_dkk - cost_same_hours_dkk: what heatmpc saved "
                                     "against the estimate, DKK (negative: it cost more)")}}))},
       {"comfort_band_k", Num("half-width of the comfort band, K")}});
  return s;
}

}  // namespace

json OpenApiDocument() {
  json paths;
  const json hp = json::array({HouseParam()});
  const std::string h = "/api/v1/houses/{house}";
  auto window = [](json params) {
    params.push_back(QueryParam("from", "window start, ISO-8601 (inclusive; default: all stored)"));
    params.push_back(QueryParam("to", "window end, ISO-8601 (exclusive; default: all stored)"));
    return params;
  };
  paths["/api/v1/health"]["get"] = Op("liveness", {{"200", Ok("server is up", Ref("Health"))}});
  paths["/openapi.json"]["get"] =
      Op("this document",
         Responses({{"200", Ok("OpenAPI 3", {{"type", "object"}})}}, false, false, false));
  paths["/metrics"]["get"] = Op(
      "Prometheus metrics: request counts and latencies by route, control-step times, fallbacks, "
      "control steps that raised an exception (heatmpc_control_step_exceptions_total, each "
      "answered with a fail-safe setpoint), per-house last-step age",
      Responses({{"200", Ok("text exposition format 0.0.4", {{"type", "string"}}, "text/plain")}},
                false, false, false));
  paths["/"]["get"] =
      Op("the dashboard (web-static/index.html, or a page saying it is not built)",
         Responses({{"200", Ok("HTML", {{"type", "string"}}, "text/html")}}, false, false, false));
  auto file_op = [](const char* summary) {
    return Op(summary,
              Responses({{"200", Ok("the file", {{"type", "string"}}, "application/octet-stream")}},
                        false, false, false),
              json::array({{{"name", "path"},
                            {"in", "path"},
                            {"required", true},
                            {"schema", {{"type", "string"}}}}}));
  };
  paths["/static/{path}"]["get"] =
      file_op("a file under web-static/ (path may contain '/'; '..' is refused)");
  paths["/vendor/uplot/{path}"]["get"] =
      file_op("the dashboard's chart library (uPlot, node_modules/uplot/dist/ as npm installs it)");
  paths["/api/v1/houses"]["get"] =
      Op("houses served",
         Responses({{"200", Ok("list", Array(Ref("HouseSummary")))}}, false, false, false));
  const json sketch =
      Obj({{"id", Str("house id")},
           {"name", Str("name")},
           {"sketch", Obj({{"rooms", Array(Obj({{"id", Str("room id")},
                                                {"name", Str("name")},
                                                {"floor", Int("storey, 0 = ground floor")},
                                                {"floor_area_m2", Num("floor area, 1-1000 m2")}},
                                               {"id", "floor_area_m2"}))},
                           {"adjacent", Array(Array(Str("room id")))},
                           {"heat_pump", Obj({{"electric_power_min_w", Num("W")},
                                              {"electric_power_max_w", Num("W")},
                                              {"supply_temperature_min_c", Num("C")},
                                              {"supply_temperature_max_c", Num("C")}})}},
                          {"rooms"})}},
          {"id", "sketch"});
  paths["/api/v1/houses"]["post"] =
      Op("create a house from a house file with an id, or from a sketch (rooms with floor areas, "
         "which rooms touch, the heat pump's limits: every model parameter scaled per area from "
         "the default house; docs/identification.md). A new house starts in shadow mode",
         Responses({{"201", Ok("created", Ref("HouseSummary"))},
                    {"409", ErrorRef("a house with this id exists")}},
                   true, false, true),
         json::array(), Body({{"oneOf", json::array({Ref("HouseFile"), sketch})}}), true);
  paths[h]["get"] =
      Op("the house file and a status summary",
         Responses({{"200", Ok("house", Ref("HouseDetail"))}}, false, true, false), hp);
  paths[h]["put"] = Op(
      "replace the house file (validated; the id in the body must be the house's or absent); the "
      "history stays; with the same rooms the estimators carry on, else they restart at the next "
      "sample; references of rooms that remain are kept; recorded as an event house_replaced",
      Responses({{"200", Ok("replaced", Obj({{"id", Str("house id")},
                                             {"name", Str("name")},
                                             {"rooms", Array(Str("room id"))},
                                             {"notes", Array(Str("what happened to the "
                                                                 "estimators, what to check"))}}))},
                 {"422", ErrorRef("invalid house file (field names the problem)")}},
                true, true, true),
      hp, Body({{"type", "object"}, {"description", "a house file (docs/house-file.md)"}}), true);
  paths[h]["delete"] =
      Op("delete the house and everything stored for it",
         Responses({{"204", {{"description", "deleted"}}}}, true, true, false), hp);
  paths[h + "/references"]["get"] =
      Op("room temperature references in force at the house's clock (schedule, away and manual "
         "values combined as PUT .../schedule says), C",
         Responses({{"200", Ok("all rooms", Ref("References"))}}, false, true, false), hp);
  paths[h + "/references"]["put"] =
      Op("change some or all references; unknown rooms and values outside the comfort range are "
         "422 and change nothing",
         Responses({{"200", Ok("the full set", Ref("References"))}}, true, true, true), hp,
         Body(Ref("References")), true);
  paths[h + "/schedule"]["get"] =
      Op("the weekly reference schedule per room and the away override (docs/schedules.md)",
         Responses({{"200", Ok("schedule", Ref("ScheduleResource"))}}, false, true, false), hp);
  paths[h + "/schedule"]["put"] =
      Op("replace the weekly schedule of every room (rooms left out have none). A room's "
         "reference is, first match wins: the away override while it lasts; a manual reference "
         "(PUT .../references) from when it was set until the room's next switch point; the "
         "schedule's switch point in force; the manual reference. Both MPCs plan with the "
         "scheduled references over their horizons. Unknown rooms, bad days, times or "
         "references are 422 naming the field and store nothing; recorded as an event "
         "schedule_set",
         Responses({{"200", Ok("the schedule now", Ref("ScheduleResource"))}}, true, true, true),
         hp, Body(Ref("Schedule")), true);
  paths[h + "/away"]["put"] =
      Op("set the away override: reference_c in the given rooms (or all) until `until`; it "
         "beats the schedule and manual references; recorded as an event away_set",
         Responses({{"200", Ok("the schedule now", Ref("ScheduleResource"))}}, true, true, true),
         hp, Body(Ref("Away")), true);
  paths[h + "/grid-limits"]["get"] = Op(
      "the grid operator's limits on the heat pump: the intervals pushed over PUT and every "
      "lock and cap in force over the 48 h from the house's clock (the house file's "
      "grid_limits windows with the pushed intervals; docs/installation.md)",
      Responses({{"200", Ok("grid limits", Ref("GridLimitsResource"))}}, false, true, false), hp);
  paths[h + "/grid-limits"]["put"] =
      Op("replace the pushed grid limits (EVU lock windows, section 14a power caps) as absolute "
         "intervals, like a forecast; an empty list clears them. The flex plan, the comfort "
         "layer and frost-safe heating keep them exactly (0 compressor minutes in a lock; "
         "electric power under a cap); more locks a day than the house file's "
         "grid_limits.max_locks_per_day (its windows counted) are 422; recorded as an event "
         "grid_limits_set",
         Responses({{"200", Ok("grid limits now", Ref("GridLimitsResource"))}}, true, true, true),
         hp, Body(Ref("GridLimits")), true);
  paths[h + "/away"]["delete"] = Op(
      "end the away override now; recorded as an event away_cleared",
      Responses({{"200", Ok("the schedule now", Ref("ScheduleResource"))}}, true, true, false), hp);
  paths[h + "/measurements"]["post"] =
      Op("one sample or {samples: [...]}, any subset of fields (one sensor per post is fine); a "
         "sample at a time already stored is merged into it field by field; a field that is "
         "null, \"unavailable\" or \"unknown\" counts as absent (listed in `ignored`); a sample "
         "opening a new 15-minute slot runs that slot's control step (and the hourly layer at a "
         "new hour) before the response, with the newest value of each field at most "
         "operation.measurement_max_age_s old; data for an earlier slot is stored but never "
         "rewrites issued setpoints (`warnings` says so)",
         Responses({{"200", Ok("stored (durably) and stepped", Ref("MeasurementsAccepted"))},
                    {"503", OverloadedRef()}},
                   true, true, true),
         hp, Body(Ref("Measurements")), true);
  const std::pair<const char*, const char*> forecasts[] = {
      {"weather", "WeatherForecast"}, {"prices", "PriceForecast"}, {"pv", "PvForecast"}};
  for (const auto& [kind, schema] : forecasts) {
    const std::string path = h + "/forecasts/" + kind;
    paths[path]["put"] = Op(
        std::string("replace the stored ") + kind +
            " forecast from its first point on; points strictly increasing in time, at most 2000",
        Responses({{"200", Ok("stored", Ref("ForecastAccepted"))}}, true, true, true), hp,
        Body(Ref(schema)), true);
    paths[path]["get"] =
        Op(std::string("the stored ") + kind +
               " forecast (default: from a day before the house's clock)",
           Responses({{"200", Ok("points", Ref(schema))}, {"422", ErrorRef("malformed from/to")}},
                     false, true, false),
           window(hp));
  }
  paths[h + "/setpoints"]["get"] =
      Op("the last setpoints (never waits for a control step in progress)",
         Responses({{"200", Ok("setpoints", Ref("Setpoints"))}}, false, true, false), hp);
  paths[h + "/budget"]["get"] =
      Op("the latest hourly plan (flex MPC)",
         Responses({{"200", Ok("plan", Ref("Budget"))}}, false, true, false), hp);
  paths[h + "/state"]["get"] = Op(
      "the estimates", Responses({{"200", Ok("estimates", Ref("State"))}}, false, true, false), hp);
  paths[h + "/measurements"]["delete"] =
      Op("delete the stored samples in [from, to) and their history (a sensor that sent "
         "rubbish); recorded as an event samples_deleted; issued setpoints stay",
         Responses({{"200", Ok("deleted", Obj({{"deleted", Int("samples deleted")},
                                               {"from", Time("window start")},
                                               {"to", Time("window end")}}))},
                    {"422", ErrorRef("from or to missing or not a time")}},
                   true, true, false),
         json::array({HouseParam(), QueryParam("from", "window start, ISO-8601", true),
                      QueryParam("to", "window end, ISO-8601 (exclusive)", true)}));
  paths[h + "/clock/rewind"]["post"] =
      Op("rewind the house's clock to before `to`: everything it received or decided at or after "
         "`to` is deleted and the control loop resumes from its newest state before it (a sample "
         "with a wrong future date froze the house); recorded as an event clock_rewound; "
         "references and forecasts stay",
         Responses({{"200", Ok("the setpoints in force after the rewind", Ref("Setpoints"))}}, true,
                   true, true),
         hp, Body(Obj({{"to", Time("delete from here on")}}, {"to"})), true);
  paths[h + "/control/step"]["post"] = Op(
      "run the step due at a time with the newest stored sample; returns the setpoints",
      Responses(
          {{"200", Ok("setpoints", Ref("Setpoints"))},
           {"409", ErrorRef("that slot was already stepped: issued setpoints are never rewritten")},
           {"503", OverloadedRef()}},
          true, true, true),
      hp, Body(Ref("StepRequest")), true);
  json history_params = window(hp);
  history_params.push_back(
      QueryParam("series", "comma-separated series names (history/series), at most 64", true));
  history_params.push_back(
      QueryParam("format", "json (default) or csv (columns series,time,value)"));
  paths[h + "/history"]["get"] =
      Op("history by series and time range",
         Responses({{"200",
                     {{"description", "points"},
                      {"content",
                       {{"application/json", {{"schema", Ref("History")}}},
                        {"text/csv", {{"schema", {{"type", "string"}}}}}}}}},
                    {"422", ErrorRef("missing or unknown series, bad time or format")}},
                   false, true, false),
         history_params);
  paths[h + "/history/series"]["get"] =
      Op("series names this house has",
         Responses({{"200", Ok("names", Ref("SeriesNames"))}}, false, true, false), hp);
  paths[h + "/kpis"]["get"] =
      Op("KPIs over a window",
         Responses({{"200", Ok("KPIs", Ref("Kpis"))}, {"422", ErrorRef("bad time")}}, false, true,
                   false),
         window(hp));
  AddAutomationOpenApi(&paths);  // forecast sources, MQTT status (api/openapi_automation.cc)
  AddModelOpenApi(&paths);       // model versions, fits, mode (api/openapi_model.cc)
  return {{"openapi", "3.0.3"},
          {"info",
           {{"title", "heatmpc"},
            {"version", "1"},
            {"description",
             "Hierarchical MPC heating controller. Units are in field names: _c degrees Celsius, "
             "_k kelvin differences, _w watts, _kwh, _w_m2, _dkk_per_kwh, _dkk, _s, _ms. Times are "
             "ISO-8601 UTC with Z. Control steps run on the house's clock (the timestamps of "
             "received data). Errors: {error: {code, message, field}}."}}},
          {"paths", paths},
          {"components",
           {{"schemas", Schemas()},
            {"securitySchemes",
             {{"bearer",
               {{"type", "http"},
                {"scheme", "bearer"},
                {"description",
                 "HEATMPC_TOKEN or DATA_DIR/token; writes always, reads only when a read token is "
                 "configured"}}}}}}}};
}

}  // namespace heatmpc::api
