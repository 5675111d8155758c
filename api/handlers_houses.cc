// Houses and references.
#include <nlohmann/json.hpp>

#include "api/handlers.h"
#include "core/common/time.h"
#include "core/house/house_sketch.h"
#include "core/io/house_file.h"
#include "service/wire_grid_limits.h"
#include "service/wire_output.h"
#include "service/wire_schedule.h"

namespace heatmpc::api::handlers {
namespace {

using nlohmann::json;

bool ValidHouseId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') {
      return false;
    }
  }
  return true;
}

json RoomIds(const HouseConfig& house) {
  json rooms = json::array();
  for (const RoomConfig& room : house.rooms) rooms.push_back(room.id);
  return rooms;
}

// The "sketch" of POST /api/v1/houses (docs/identification.md, "A new house").
bool ParseSketch(const json& body, HouseSketch* sketch, Response* response) {
  auto bad = [&](const std::string& field, const std::string& message) {
    *response = ErrorResponse({422, "invalid", message, field});
    return false;
  };
  const json& s = body["sketch"];
  if (!s.is_object())
    return bad("/sketch", "sketch must be an object {rooms, adjacent, heat_pump}");
  for (const auto& [key, value] : s.items()) {
    if (key != "rooms" && key != "adjacent" && key != "heat_pump") {
      return bad("/sketch/" + key, "unknown field '" + key + "'");
    }
  }
  sketch->id = body["id"].get<std::string>();
  if (body.contains("name") && body["name"].is_string()) sketch->name = body["name"];
  if (!s.contains("rooms") || !s["rooms"].is_array()) {
    return bad("/sketch/rooms", "rooms must be a list of {id, name, floor, floor_area_m2}");
  }
  for (size_t i = 0; i < s["rooms"].size(); ++i) {
    const json& r = s["rooms"][i];
    const std::string at = "/sketch/rooms/" + std::to_string(i);
    if (!r.is_object()) return bad(at, "a room must be an object");
    RoomSketch room;
    if (!r.contains("id") || !r["id"].is_string()) return bad(at + "/id", "id must be a string");
    room.id = r["id"];
    if (r.contains("name")) {
      if (!r["name"].is_string()) return bad(at + "/name", "name must be a string");
      room.name = r["name"];
    }
    if (r.contains("floor")) {
      if (!r["floor"].is_number_integer()) return bad(at + "/floor", "floor must be an integer");
      room.floor = r["floor"];
    }
    if (!r.contains("floor_area_m2") || !r["floor_area_m2"].is_number()) {
      return bad(at + "/floor_area_m2", "floor_area_m2 must be a number, m2");
    }
    room.floor_area_m2 = r["floor_area_m2"];
    sketch->rooms.push_back(room);
  }
  if (s.contains("adjacent")) {
    if (!s["adjacent"].is_array())
      return bad("/sketch/adjacent", "adjacent must be a list of pairs");
    for (size_t i = 0; i < s["adjacent"].size(); ++i) {
      const json& p = s["adjacent"][i];
      if (!p.is_array() || p.size() != 2 || !p[0].is_string() || !p[1].is_string()) {
        return bad("/sketch/adjacent/" + std::to_string(i), "a pair of room ids [\"a\", \"b\"]");
      }
      sketch->adjacent.emplace_back(p[0].get<std::string>(), p[1].get<std::string>());
    }
  }
  if (s.contains("heat_pump")) {
    const json& h = s["heat_pump"];
    if (!h.is_object()) return bad("/sketch/heat_pump", "heat_pump must be an object");
    const std::pair<const char*, std::optional<double>*> fields[] = {
        {"electric_power_min_w", &sketch->electric_power_min_w},
        {"electric_power_max_w", &sketch->electric_power_max_w},
        {"supply_temperature_min_c", &sketch->supply_temperature_min_c},
        {"supply_temperature_max_c", &sketch->supply_temperature_max_c}};
    for (const auto& [key, value] : h.items()) {
      bool known = false;
      for (const auto& [name, out] : fields) {
        if (key != name) continue;
        known = true;
        if (!value.is_number()) return bad("/sketch/heat_pump/" + key, key + " must be a number");
        *out = value.get<double>();
      }
      if (!known) return bad("/sketch/heat_pump/" + key, "unknown field '" + key + "'");
    }
  }
  return true;
}

}  // namespace

Response ListHouses(const Context& c) {
  json list = json::array();
  for (const auto& house : c.service->Houses()) {
    list.push_back({{"id", house->house().id},
                    {"name", house->house().name},
                    {"rooms", RoomIds(house->house())}});
  }
  return JsonResponse(list.dump());
}

// GET .../houses/{id} adds the read-only "status" object: a body read back from GET is
// taken without it (GET -> PUT or POST round-trips). Any other use of the key is refused.
static void StripReadOnlyStatus(json* body) {
  if (!body->is_object()) return;
  if (auto st = body->find("status");
      st != body->end() && st->is_object() && st->contains("setpoint_source")) {
    body->erase(st);
  }
}

Response GetHouse(const Context& c, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  json body = json::parse(HouseToJson(house->house()));
  auto s = house->snapshot();
  body["status"] = {
      {"last_step", s->last_step_s ? json(FormatTime(s->last_step_s)) : json(nullptr)},
      {"last_measurement",
       s->last_measurement_s ? json(FormatTime(s->last_measurement_s)) : json(nullptr)},
      {"setpoint_source", SetpointSourceName(s->setpoints.source)},
      {"stale", s->setpoints.stale},
      {"has_plan", s->plan.has_value()},
      {"steps_run_since_start", s->steps_run},
      {"storage_error", s->storage_error.empty() ? json(nullptr) : json(s->storage_error)}};
  return JsonResponse(body.dump());
}

Response CreateHouse(const Context& c, const Request& request) {
  StatusOr<json> parsed_body = service::ParseJsonBody(request.body);
  if (!parsed_body.ok()) return StatusResponse(parsed_body.status());
  json body = *parsed_body;
  StripReadOnlyStatus(&body);
  if (!body.is_object())
    return ErrorResponse({422, "wrong_type", "the body must be a house file object", ""});
  const char* rule = "1-64 letters, digits, '-', '_' or '.' (it is part of the house's URL)";
  if (!body.contains("id")) {
    return ErrorResponse({422, "missing", std::string("id is required: ") + rule, "/id"});
  }
  if (!body["id"].is_string()) {
    return ErrorResponse({422, "wrong_type", std::string("id must be a string of ") + rule, "/id"});
  }
  if (const std::string id = body["id"].get<std::string>(); !ValidHouseId(id)) {
    return ErrorResponse({422, "invalid", "id '" + id + "' is not allowed: use " + rule, "/id"});
  }
  HouseFileResult parsed;
  if (body.contains("sketch")) {
    // A new house from its rooms, areas, adjacency and heat-pump limits.
    if (!c.options.sketch_reference) {
      return ErrorResponse(
          {422, "invalid", "this server has no reference house to scale a sketch from", "/sketch"});
    }
    HouseSketch sketch;
    Response refused;
    if (!ParseSketch(body, &sketch, &refused)) return refused;
    StatusOr<HouseConfig> house = HouseFromSketch(*c.options.sketch_reference, sketch);
    if (!house.ok()) return StatusResponse(house.status());
    parsed.house = std::move(house).value();
  } else {
    parsed = ParseHouseJson(body.dump());
  }
  if (!parsed.ok()) {
    std::string message;
    for (const FieldProblem& p : parsed.problems) {
      message +=
          (message.empty() ? "" : "; ") + (p.path.empty() ? "(file)" : p.path) + ": " + p.message;
    }
    return ErrorResponse({422, "invalid_house", message, parsed.problems.front().path});
  }
  const std::string stored_json = HouseToJson(parsed.house);
  Status s = c.service->CreateHouse(parsed.house, stored_json);
  if (s.code() == StatusCode::kFailedPrecondition) {
    return ErrorResponse({409, "house_exists", s.message(), "/id"});
  }
  if (!s.ok()) return StatusResponse(s);
  const HouseConfig& house = parsed.house;
  Response response = JsonResponse(
      json{{"id", house.id}, {"name", house.name}, {"rooms", RoomIds(house)}}.dump(), 201);
  response.headers["Location"] = "/api/v1/houses/" + house.id;
  return response;
}

Response PutHouse(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  StatusOr<json> parsed_body = service::ParseJsonBody(request.body);
  if (!parsed_body.ok()) return StatusResponse(parsed_body.status());
  json body = *parsed_body;
  if (!body.is_object()) {
    return ErrorResponse({422, "wrong_type", "the body must be a house file object", ""});
  }
  StripReadOnlyStatus(&body);
  const std::string& id = params.at("house");
  if (body.contains("id") && body["id"] != id) {
    return ErrorResponse(
        {422, "invalid", "the id in the body must be the house's ('" + id + "') or absent", "/id"});
  }
  body["id"] = id;
  HouseFileResult parsed = ParseHouseJson(body.dump());
  if (!parsed.ok()) {
    std::string message;
    for (const FieldProblem& p : parsed.problems) {
      message +=
          (message.empty() ? "" : "; ") + (p.path.empty() ? "(file)" : p.path) + ": " + p.message;
    }
    return ErrorResponse({422, "invalid_house", message, parsed.problems.front().path});
  }
  std::vector<std::string> notes;
  if (Status s = c.service->ReplaceHouse(parsed.house, HouseToJson(parsed.house), &notes);
      !s.ok()) {
    return StatusResponse(s);
  }
  const HouseConfig& h = parsed.house;
  return JsonResponse(
      json{{"id", h.id}, {"name", h.name}, {"rooms", RoomIds(h)}, {"notes", notes}}.dump());
}

Response DeleteHouse(const Context& c, const PathParams& params) {
  if (Status s = c.service->DeleteHouse(params.at("house")); !s.ok()) {
    if (s.code() == StatusCode::kNotFound) {
      return ErrorResponse({404, "unknown_house", s.message(), ""});
    }
    return StatusResponse(s);
  }
  Response response;
  response.status = 204;
  return response;
}

Response GetReferences(const Context& c, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  return JsonResponse(service::ReferencesJson(*house->snapshot(), house->house()).dump());
}

Response PutReferences(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  StatusOr<json> body = service::ParseJsonBody(request.body);
  if (!body.ok()) return StatusResponse(body.status());
  std::vector<std::pair<int, double>> references;
  if (Status s = service::ParseReferences(*body, house->house(), &references); !s.ok()) {
    return StatusResponse(s);
  }
  if (Status s = house->SetReferences(references); !s.ok()) return StatusResponse(s);
  return JsonResponse(service::ReferencesJson(*house->snapshot(), house->house()).dump());
}

Response GetSchedule(const Context& c, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  return JsonResponse(service::ScheduleResourceJson(*house->snapshot(), house->house()).dump());
}

Response PutSchedule(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  StatusOr<json> body = service::ParseJsonBody(request.body);
  if (!body.ok()) return StatusResponse(body.status());
  ReferenceSchedule schedule;
  if (Status s = service::ParseSchedule(*body, house->house(), &schedule); !s.ok()) {
    return StatusResponse(s);
  }
  if (Status s = house->SetSchedule(schedule); !s.ok()) return StatusResponse(s);
  return JsonResponse(service::ScheduleResourceJson(*house->snapshot(), house->house()).dump());
}

Response PutAway(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  StatusOr<json> body = service::ParseJsonBody(request.body);
  if (!body.ok()) return StatusResponse(body.status());
  AwayOverride away;
  if (Status s = service::ParseAway(*body, house->house(), &away); !s.ok()) {
    return StatusResponse(s);
  }
  if (Status s = house->SetAway(away); !s.ok()) return StatusResponse(s);
  return JsonResponse(service::ScheduleResourceJson(*house->snapshot(), house->house()).dump());
}

Response DeleteAway(const Context& c, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  if (Status s = house->SetAway(std::nullopt); !s.ok()) return StatusResponse(s);
  return JsonResponse(service::ScheduleResourceJson(*house->snapshot(), house->house()).dump());
}

Response GetGridLimits(const Context& c, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  return JsonResponse(service::GridLimitsResourceJson(*house->snapshot(), house->house()).dump());
}

Response PutGridLimits(const Context& c, const Request& request, const PathParams& params) {
  Response response;
  auto house = FindHouse(c, params, &response);
  if (!house) return response;
  StatusOr<json> body = service::ParseJsonBody(request.body);
  if (!body.ok()) return StatusResponse(body.status());
  std::vector<GridLimitInterval> intervals;
  if (Status s = service::ParseGridLimits(*body, house->house(), &intervals); !s.ok()) {
    return StatusResponse(s);
  }
  if (Status s = house->SetGridLimits(intervals); !s.ok()) return StatusResponse(s);
  return JsonResponse(service::GridLimitsResourceJson(*house->snapshot(), house->house()).dump());
}

}  // namespace heatmpc::api::handlers
