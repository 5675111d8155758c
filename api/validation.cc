#include "api/validation.h"

#include <cmath>

#include "core/common/time.h"
#include "core/common/units.h"

namespace heatmpc::api {
namespace {

using nlohmann::json;

ApiError Invalid(const std::string& field, const std::string& message,
                 const std::string& code = "invalid") {
  return ApiError{422, code, message, field};
}

// JSON pointer escaping (RFC 6901) for keys such as room ids.
std::string Escape(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string Pointer(const std::string& parent, const std::string& key) {
  std::string pointer = parent;
  pointer += '/';
  pointer += Escape(key);
  return pointer;
}

bool Number(const json& value, const std::string& field, double min, double max, double* out,
            ApiError* error) {
  if (!value.is_number()) {
    *error = Invalid(field, "must be a number", "wrong_type");
    return false;
  }
  const double v = value.get<double>();
  if (!std::isfinite(v)) {
    *error = Invalid(field, "must be finite", "not_finite");
    return false;
  }
  if (v < min || v > max) {
    char text[160];
    std::snprintf(text, sizeof text, "%g is outside the accepted range [%g, %g]", v, min, max);
    *error = Invalid(field, text, "out_of_range");
    return false;
  }
  *out = v;
  return true;
}

bool Time(const json& value, const std::string& field, int64_t* out, ApiError* error) {
  if (!value.is_string()) {
    *error = Invalid(field, "must be an ISO-8601 time string such as 2021-01-04T06:15:00Z",
                     "wrong_type");
    return false;
  }
  auto t = ParseTime(value.get<std::string>());
  if (!t) {
    *error = Invalid(field, "is not an ISO-8601 time with Z or an offset", "bad_time");
    return false;
  }
  *out = *t;
  return true;
}

bool Object(const json& value, const std::string& field, ApiError* error) {
  if (value.is_object()) return true;
  *error = Invalid(field, "must be an object", "wrong_type");
  return false;
}

bool ParseSample(const json& j, const std::string& at, const HouseConfig& house,
                 const InputRanges& r, Measurement* m, ApiError* error) {
  if (!Object(j, at, error)) return false;
  const size_t rooms = house.rooms.size();
  m->room_temperature_k.assign(rooms, std::nullopt);
  m->valves_open.assign(rooms, std::nullopt);
  if (!j.contains("time")) {
    *error = Invalid(at + "/time", "is required", "missing");
    return false;
  }
  for (const auto& [key, value] : j.items()) {
    const std::string field = at + Pointer("", key);
    double v = 0.0;
    if (key == "time") {
      if (!Time(value, field, &m->time_s, error)) return false;
    } else if (key == "room_temperatures_c" || key == "valves_open") {
      if (!Object(value, field, error)) return false;
      for (const auto& [room, entry] : value.items()) {
        const std::string room_field = Pointer(field, room);
        const int index = house.RoomIndex(room);
        if (index < 0) {
          *error = ApiError{422, "unknown_room",
                            "house '" + house.id + "' has no room '" + room + "'", room_field};
          return false;
        }
        if (key == "valves_open") {
          if (!entry.is_boolean()) {
            *error = Invalid(room_field, "must be true or false", "wrong_type");
            return false;
          }
          m->valves_open[index] = entry.get<bool>();
        } else {
          if (!Number(entry, room_field, r.room_temperature_min_c, r.room_temperature_max_c, &v,
                      error)) {
            return false;
          }
          m->room_temperature_k[index] = KelvinFromCelsius(v);
        }
      }
    } else if (key == "outdoor_temperature_c") {
      if (!Number(value, field, r.outdoor_temperature_min_c, r.outdoor_temperature_max_c, &v,
                  error)) {
        return false;
      }
      m->outdoor_temperature_k = KelvinFromCelsius(v);
    } else if (key == "solar_irradiance_w_m2") {
      if (!Number(value, field, 0.0, r.solar_irradiance_max_w_m2, &v, error)) return false;
      m->solar_irradiance_w_m2 = v;
    } else if (key == "supply_temperature_c" || key == "return_temperature_c") {
      if (!Number(value, field, r.water_temperature_min_c, r.water_temperature_max_c, &v, error)) {
        return false;
      }
      (key == "supply_temperature_c" ? m->supply_temperature_k : m->return_temperature_k) =
          KelvinFromCelsius(v);
    } else if (key == "heat_pump_electric_power_w") {
      if (!Number(value, field, 0.0, r.electric_power_max_w, &v, error)) return false;
      m->heat_pump_electric_power_w = v;
    } else if (key == "pv_power_w") {
      if (!Number(value, field, 0.0, r.pv_power_max_w, &v, error)) return false;
      m->pv_power_w = v;
    } else {
      *error = Invalid(field, "unknown field '" + key + "'", "unknown_field");
      return false;
    }
  }
  return true;
}

}  // namespace

bool CheckJsonContentType(const std::string& content_type, ApiError* error) {
  std::string type = content_type.substr(0, content_type.find(';'));
  while (!type.empty() && type.back() == ' ') type.pop_back();
  for (char& c : type) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (type == "application/json") return true;
  *error = ApiError{415, "unsupported_media_type",
                    "Content-Type must be application/json, got '" + content_type + "'", ""};
  return false;
}

bool ParseJsonBody(const std::string& body, json* out, ApiError* error) {
  try {
    *out = json::parse(body);
    return true;
  } catch (const json::exception& e) {
    *error = ApiError{400, "malformed_json", std::string("malformed JSON: ") + e.what(), ""};
    return false;
  }
}

bool ParseMeasurements(const json& body, const HouseConfig& house, const InputRanges& ranges,
                       size_t max_samples, std::vector<Measurement>* samples,
                       std::vector<std::string>* pointers, ApiError* error) {
  if (!Object(body, "", error)) return false;
  samples->clear();
  pointers->clear();
  if (body.contains("samples")) {
    if (body.size() != 1) {
      *error = Invalid("", "a body with \"samples\" may carry nothing else", "unknown_field");
      return false;
    }
    const json& list = body["samples"];
    if (!list.is_array()) {
      *error = Invalid("/samples", "must be an array", "wrong_type");
      return false;
    }
    if (list.empty()) {
      *error = Invalid("/samples", "must hold at least one sample", "empty");
      return false;
    }
    if (list.size() > max_samples) {
      *error =
          ApiError{413, "too_many_samples",
                   "at most " + std::to_string(max_samples) + " samples per request", "/samples"};
      return false;
    }
    for (size_t i = 0; i < list.size(); ++i) {
      Measurement m;
      const std::string at = "/samples/" + std::to_string(i);
      if (!ParseSample(list[i], at, house, ranges, &m, error)) return false;
      samples->push_back(std::move(m));
      pointers->push_back(at);
    }
    return true;
  }
  Measurement m;
  if (!ParseSample(body, "", house, ranges, &m, error)) return false;
  samples->push_back(std::move(m));
  pointers->push_back("");
  return true;
}

bool ParseReferences(const json& body, const HouseConfig& house,
                     std::vector<std::pair<int, double>>* references, ApiError* error) {
  if (!Object(body, "", error)) return false;
  for (const auto& [key, value] : body.items()) {
    if (key != "rooms") {
      *error = Invalid(Pointer("", key), "unknown field '" + key + "'", "unknown_field");
      return false;
    }
  }
  if (!body.contains("rooms")) {
    *error = Invalid("/rooms", "is required", "missing");
    return false;
  }
  if (!Object(body["rooms"], "/rooms", error)) return false;
  references->clear();
  for (const auto& [room, value] : body["rooms"].items()) {
    const std::string field = Pointer("/rooms", room);
    const int index = house.RoomIndex(room);
    if (index < 0) {
      *error = ApiError{422, "unknown_room", "house '" + house.id + "' has no room '" + room + "'",
                        field};
      return false;
    }
    double v = 0.0;
    if (!Number(value, field, house.comfort.reference_min_c, house.comfort.reference_max_c, &v,
                error)) {
      return false;
    }
    references->emplace_back(index, v);
  }
  return true;
}

const char* ForecastKindName(ForecastKind kind) {
  switch (kind) {
    case ForecastKind::kWeather:
      return "weather";
    case ForecastKind::kPrices:
      return "prices";
    case ForecastKind::kPv:
      return "pv";
  }
  return "?";
}

int64_t ParsedForecast::first_time_s() const {
  if (!weather.empty()) return weather.front().time_s;
  if (!prices.empty()) return prices.front().time_s;
  if (!pv.empty()) return pv.front().time_s;
  return 0;
}

size_t ParsedForecast::size() const { return weather.size() + prices.size() + pv.size(); }

bool ParseForecast(const json& body, ForecastKind kind, const InputRanges& r, size_t max_points,
                   ParsedForecast* forecast, ApiError* error) {
  if (!Object(body, "", error)) return false;
  *forecast = ParsedForecast();
  for (const auto& [key, value] : body.items()) {
    if (key == "issued_at") {
      if (!Time(value, "/issued_at", &forecast->issued_at_s, error)) return false;
    } else if (key != "points") {
      *error = Invalid(Pointer("", key), "unknown field '" + key + "'", "unknown_field");
      return false;
    }
  }
  if (!body.contains("points") || !body["points"].is_array() || body["points"].empty()) {
    *error = Invalid("/points", "must be a non-empty array",
                     body.contains("points") ? "wrong_type" : "missing");
    return false;
  }
  const json& points = body["points"];
  if (points.size() > max_points) {
    *error = ApiError{413, "too_many_points",
                      "at most " + std::to_string(max_points) + " points per forecast", "/points"};
    return false;
  }
  int64_t previous_s = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const std::string at = "/points/" + std::to_string(i);
    const json& p = points[i];
    if (!Object(p, at, error)) return false;
    if (!p.contains("time")) {
      *error = Invalid(at + "/time", "is required", "missing");
      return false;
    }
    int64_t time_s = 0;
    double a = 0.0, b = 0.0;
    bool has_a = false, has_b = false;
    for (const auto& [key, value] : p.items()) {
      const std::string field = at + Pointer("", key);
      if (key == "time") {
        if (!Time(value, field, &time_s, error)) return false;
      } else if (kind == ForecastKind::kWeather && key == "outdoor_temperature_c") {
        if (!Number(value, field, r.outdoor_temperature_min_c, r.outdoor_temperature_max_c, &a,
                    error)) {
          return false;
        }
        has_a = true;
      } else if (kind == ForecastKind::kWeather && key == "solar_irradiance_w_m2") {
        if (!Number(value, field, 0.0, r.solar_irradiance_max_w_m2, &b, error)) return false;
        has_b = true;
      } else if (kind == ForecastKind::kPrices && key == "price_dkk_per_kwh") {
        if (!Number(value, field, r.price_min_dkk_per_kwh, r.price_max_dkk_per_kwh, &a, error)) {
          return false;
        }
        has_a = true;
      } else if (kind == ForecastKind::kPv && key == "pv_power_w") {
        if (!Number(value, field, 0.0, r.pv_power_max_w, &a, error)) return false;
        has_a = true;
      } else {
        *error = Invalid(field, "unknown field '" + key + "'", "unknown_field");
        return false;
      }
    }
    const char* required = kind == ForecastKind::kWeather  ? "outdoor_temperature_c"
                           : kind == ForecastKind::kPrices ? "price_dkk_per_kwh"
                                                           : "pv_power_w";
    if (!has_a) {
      *error = Invalid(at + "/" + required, "is required", "missing");
      return false;
    }
    if (i > 0 && time_s <= previous_s) {
      *error = Invalid(at + "/time", "points must be strictly increasing in time", "not_sorted");
      return false;
    }
    previous_s = time_s;
    switch (kind) {
      case ForecastKind::kWeather:
        forecast->weather.push_back({time_s, KelvinFromCelsius(a), has_b ? b : 0.0});
        break;
      case ForecastKind::kPrices:
        forecast->prices.push_back({time_s, a});
        break;
      case ForecastKind::kPv:
        forecast->pv.push_back({time_s, a});
        break;
    }
  }
  return true;
}

bool ParseStepRequest(const json& body, int64_t* time_s, ApiError* error) {
  if (!Object(body, "", error)) return false;
  for (const auto& [key, value] : body.items()) {
    if (key != "time") {
      *error = Invalid(Pointer("", key), "unknown field '" + key + "'", "unknown_field");
      return false;
    }
  }
  if (!body.contains("time")) {
    *error = Invalid("/time", "is required", "missing");
    return false;
  }
  return Time(body["time"], "/time", time_s, error);
}

json MeasurementToJson(const Measurement& m, const HouseConfig& house) {
  json j = {{"time", FormatTime(m.time_s)}};
  json rooms = json::object(), valves = json::object();
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    if (i < m.room_temperature_k.size() && m.room_temperature_k[i]) {
      rooms[house.rooms[i].id] = CelsiusFromKelvin(*m.room_temperature_k[i]);
    }
    if (i < m.valves_open.size() && m.valves_open[i]) valves[house.rooms[i].id] = *m.valves_open[i];
  }
  if (!rooms.empty()) j["room_temperatures_c"] = rooms;
  if (!valves.empty()) j["valves_open"] = valves;
  if (m.outdoor_temperature_k)
    j["outdoor_temperature_c"] = CelsiusFromKelvin(*m.outdoor_temperature_k);
  if (m.solar_irradiance_w_m2) j["solar_irradiance_w_m2"] = *m.solar_irradiance_w_m2;
  if (m.supply_temperature_k)
    j["supply_temperature_c"] = CelsiusFromKelvin(*m.supply_temperature_k);
  if (m.return_temperature_k)
    j["return_temperature_c"] = CelsiusFromKelvin(*m.return_temperature_k);
  if (m.heat_pump_electric_power_w) j["heat_pump_electric_power_w"] = *m.heat_pump_electric_power_w;
  if (m.pv_power_w) j["pv_power_w"] = *m.pv_power_w;
  return j;
}

}  // namespace heatmpc::api
