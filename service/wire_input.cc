#include "service/wire_input.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <set>

#include "core/common/time.h"
#include "core/common/units.h"

namespace heatmpc::service {
namespace {

using nlohmann::json;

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
  return JsonPointer(parent, key);
}

Status Number(const json& value, const std::string& field, double min, double max, double* out) {
  if (!value.is_number()) {
    return InvalidField(field, "must be a number", "wrong_type");
  }
  const double v = value.get<double>();
  if (!std::isfinite(v)) {
    return InvalidField(field, "must be finite", "not_finite");
  }
  if (v < min || v > max) {
    char text[160];
    std::snprintf(text, sizeof text, "%g is outside the accepted range [%g, %g]", v, min, max);
    return InvalidField(field, text, "out_of_range");
  }
  *out = v;
  return Status::Ok();
}

Status Time(const json& value, const std::string& field, int64_t* out) {
  if (!value.is_string()) {
    return InvalidField(field, "must be an ISO-8601 time string such as 2021-01-04T06:15:00Z",
                        "wrong_type");
  }
  auto t = ParseTime(value.get<std::string>());
  if (!t) {
    return InvalidField(field, "is not an ISO-8601 time with Z or an offset", "bad_time");
  }
  *out = *t;
  return Status::Ok();
}

Status Object(const json& value, const std::string& field) {
  if (value.is_object()) return Status::Ok();
  return InvalidField(field, field.empty() ? "the body must be a JSON object" : "must be an object",
                      "wrong_type");
}

// What Home Assistant and others send for a sensor that has no value right now.
bool NoValue(const json& value) {
  if (value.is_null()) return true;
  if (!value.is_string()) return false;
  const std::string& s = value.get_ref<const std::string&>();
  return s == "unavailable" || s == "unknown";
}

// A sensor's state as Home Assistant sends it: its states are strings ("20.9", "on"/"off"),
// so a number or a boolean may come as one. Used for measurements only (a forecast is
// built by a program and stays strict).
json SensorValue(const json& value, bool boolean) {
  if (!value.is_string()) return value;
  const std::string& s = value.get_ref<const std::string&>();
  if (boolean) {
    if (s == "on" || s == "true" || s == "open") return true;
    if (s == "off" || s == "false" || s == "closed") return false;
    return value;
  }
  if (s.empty() || std::isspace(static_cast<unsigned char>(s.front()))) return value;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return value;  // not wholly a number: refused as a string
  return v;
}

Status ParseSample(const json& j, const std::string& at, const HouseConfig& house,
                   const InputRanges& r, Measurement* m, std::vector<std::string>* ignored) {
  if (Status st = Object(j, at); !st.ok()) return st;
  const size_t rooms = house.rooms.size();
  m->room_temperature_k.assign(rooms, std::nullopt);
  m->valves_open.assign(rooms, std::nullopt);
  if (!j.contains("time")) {
    return InvalidField(at + "/time", "is required", "missing");
  }
  for (const auto& [key, value] : j.items()) {
    const std::string field = at + Pointer("", key);
    double v = 0.0;
    if (key != "time" && key != "room_temperatures_c" && key != "valves_open" && NoValue(value)) {
      if (ignored != nullptr) ignored->push_back(field);
      continue;
    }
    if (key == "time") {
      if (Status st = Time(value, field, &m->time_s); !st.ok()) return st;
    } else if (key == "room_temperatures_c" || key == "valves_open") {
      if (Status st = Object(value, field); !st.ok()) return st;
      for (const auto& [room, entry] : value.items()) {
        const std::string room_field = Pointer(field, room);
        const int index = house.RoomIndex(room);
        if (index < 0) {
          return InvalidField(room_field, "house '" + house.id + "' has no room '" + room + "'",
                              "unknown_room");
        }
        if (NoValue(entry)) {
          if (ignored != nullptr) ignored->push_back(room_field);
          continue;
        }
        if (key == "valves_open") {
          const json open = SensorValue(entry, true);
          if (!open.is_boolean()) {
            return InvalidField(room_field, "must be true or false (or \"on\"/\"off\")",
                                "wrong_type");
          }
          m->valves_open[index] = open.get<bool>();
        } else {
          if (Status st = Number(SensorValue(entry, false), room_field, r.room_temperature_min_c,
                                 r.room_temperature_max_c, &v);
              !st.ok())
            return st;
          m->room_temperature_k[index] = KelvinFromCelsius(v);
        }
      }
    } else if (key == "outdoor_temperature_c") {
      if (Status st = Number(SensorValue(value, false), field, r.outdoor_temperature_min_c,
                             r.outdoor_temperature_max_c, &v);
          !st.ok())
        return st;
      m->outdoor_temperature_k = KelvinFromCelsius(v);
    } else if (key == "solar_irradiance_w_m2") {
      if (Status st =
              Number(SensorValue(value, false), field, 0.0, r.solar_irradiance_max_w_m2, &v);
          !st.ok())
        return st;
      m->solar_irradiance_w_m2 = v;
    } else if (key == "supply_temperature_c" || key == "return_temperature_c") {
      if (Status st = Number(SensorValue(value, false), field, r.water_temperature_min_c,
                             r.water_temperature_max_c, &v);
          !st.ok())
        return st;
      (key == "supply_temperature_c" ? m->supply_temperature_k : m->return_temperature_k) =
          KelvinFromCelsius(v);
    } else if (key == "heat_pump_electric_power_w") {
      if (Status st = Number(SensorValue(value, false), field, 0.0, r.electric_power_max_w, &v);
          !st.ok())
        return st;
      m->heat_pump_electric_power_w = v;
    } else if (key == "pv_power_w") {
      if (Status st = Number(SensorValue(value, false), field, 0.0, r.pv_power_max_w, &v); !st.ok())
        return st;
      m->pv_power_w = v;
    } else {
      return InvalidField(field, "unknown field '" + key + "'", "unknown_field");
    }
  }
  return Status::Ok();
}

}  // namespace

Status InvalidField(const std::string& field, const std::string& message,
                    const std::string& reason) {
  return InvalidArgument(message).WithReason(reason).WithField(field);
}

std::string JsonPointer(const std::string& parent, const std::string& key) {
  std::string pointer = parent;
  pointer += '/';
  pointer += Escape(key);
  return pointer;
}

namespace {

// Offset of the first byte that is not part of well-formed UTF-8 (RFC 3629: no overlong
// forms, no surrogates, at most U+10FFFF), or npos.
size_t FirstInvalidUtf8(const std::string& s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const size_t n = s.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = p[i];
    size_t len = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return i;
    }
    if (i + len > n || p[i + 1] < lo || p[i + 1] > hi) return i;
    for (size_t k = 2; k < len; ++k) {
      if (p[i + k] < 0x80 || p[i + k] > 0xBF) return i;
    }
    i += len;
  }
  return std::string::npos;
}

// Thrown from the parser callback to stop at a structural problem nlohmann accepts.
struct BodyProblem {
  std::string reason, message, pointer;
};

// Tracks where the parser is (a JSON pointer) to name duplicate keys and refuses nesting
// deeper than any body of ours needs. nlohmann accepts both (the last duplicate wins).
class StructureCheck {
 public:
  static constexpr int kMaxDepth = 32;
  bool operator()(int depth, json::parse_event_t event, const json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (depth >= kMaxDepth) {
          throw BodyProblem{"too_deep",
                            "nested deeper than " + std::to_string(kMaxDepth) + " levels", Path()};
        }
        frames_.push_back({event == json::parse_event_t::array_start, 0, {}, {}});
        break;
      case json::parse_event_t::key: {
        Frame& f = frames_.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(*f.key).second) {
          throw BodyProblem{"duplicate_key",
                            "the key '" + *f.key +
                                "' appears twice in one object: send each "
                                "field once",
                            Path()};
        }
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames_.pop_back();
        Advance();
        break;
      case json::parse_event_t::value:
        Advance();
        break;
    }
    return true;
  }

  // Where the parser is now: the JSON pointer of the value being read ("" at the top).
  std::string Path() const {
    std::string p;
    for (const Frame& f : frames_) {
      if (f.array) {
        p.append("/").append(std::to_string(f.index));
      } else if (f.key) {
        p = JsonPointer(p, *f.key);
      }
    }
    return p;
  }

 private:
  struct Frame {
    bool array = false;
    size_t index = 0;
    std::optional<std::string> key;  // the current key of an object
    std::set<std::string> keys;
  };
  void Advance() {
    if (frames_.empty()) return;
    Frame& f = frames_.back();
    if (f.array) {
      ++f.index;
    } else {
      f.key.reset();
    }
  }
  std::vector<Frame> frames_;
};

}  // namespace

StatusOr<json> ParseJsonBody(const std::string& body) {
  if (body.empty()) {
    // Say what is wrong rather than the parser's "unexpected end of input" (a POST without
    // a body; endpoints whose fields are all optional take it as {} before calling this).
    return Malformed("the body is empty: this request needs a JSON body with its fields")
        .WithReason("empty_body");
  }
  if (const size_t bad = FirstInvalidUtf8(body); bad != std::string::npos) {
    std::string message = "the body is not valid UTF-8 (byte ";
    message.append(std::to_string(bad)).append(" of ").append(std::to_string(body.size()));
    return Malformed(message.append(")")).WithReason("invalid_utf8");
  }
  StructureCheck check;
  try {
    return json::parse(body, [&check](int depth, json::parse_event_t event, json& parsed) {
      return check(depth, event, parsed);
    });
  } catch (const BodyProblem& p) {
    return Malformed(p.message).WithReason(p.reason).WithField(p.pointer);
  } catch (const json::out_of_range& e) {
    // A number beyond double (1e400): the field is known, the body is well-formed otherwise.
    const std::string where = check.Path();
    return Malformed((where.empty() ? std::string("the body is a number too large for a double: ")
                                    : "a number too large for a double at " + where + ": ") +
                     e.what())
        .WithReason("number_too_large")
        .WithField(where);
  } catch (const json::exception& e) {
    // Name where the parser was, too: the value being read when it broke.
    return Malformed(std::string("malformed JSON: ") + e.what())
        .WithReason("malformed_json")
        .WithField(check.Path());
  }
}

Status ParseMeasurements(const json& body, const HouseConfig& house, const InputRanges& ranges,
                         size_t max_samples, std::vector<Measurement>* samples,
                         std::vector<std::string>* pointers, std::vector<std::string>* ignored) {
  if (ignored != nullptr) ignored->clear();
  if (Status st = Object(body, ""); !st.ok()) return st;
  samples->clear();
  pointers->clear();
  if (body.contains("samples")) {
    if (body.size() != 1) {
      return InvalidField("", "a body with \"samples\" may carry nothing else", "unknown_field");
    }
    const json& list = body["samples"];
    if (!list.is_array()) {
      return InvalidField("/samples", "must be an array", "wrong_type");
    }
    if (list.empty()) {
      return InvalidField("/samples", "must hold at least one sample", "empty");
    }
    if (list.size() > max_samples) {
      return ResourceExhausted("at most " + std::to_string(max_samples) + " samples per request")
          .WithReason("too_many_samples")
          .WithField("/samples");
    }
    for (size_t i = 0; i < list.size(); ++i) {
      Measurement m;
      const std::string at = "/samples/" + std::to_string(i);
      if (Status st = ParseSample(list[i], at, house, ranges, &m, ignored); !st.ok()) return st;
      samples->push_back(std::move(m));
      pointers->push_back(at);
    }
    return Status::Ok();
  }
  Measurement m;
  if (Status st = ParseSample(body, "", house, ranges, &m, ignored); !st.ok()) return st;
  samples->push_back(std::move(m));
  pointers->push_back("");
  return Status::Ok();
}

Status ParseReferences(const json& body, const HouseConfig& house,
                       std::vector<std::pair<int, double>>* references) {
  if (Status st = Object(body, ""); !st.ok()) return st;
  for (const auto& [key, value] : body.items()) {
    if (key != "rooms") {
      return InvalidField(Pointer("", key), "unknown field '" + key + "'", "unknown_field");
    }
  }
  if (!body.contains("rooms")) {
    return InvalidField("/rooms", "is required", "missing");
  }
  if (Status st = Object(body["rooms"], "/rooms"); !st.ok()) return st;
  references->clear();
  for (const auto& [room, value] : body["rooms"].items()) {
    const std::string field = Pointer("/rooms", room);
    const int index = house.RoomIndex(room);
    if (index < 0) {
      return InvalidField(field, "house '" + house.id + "' has no room '" + room + "'",
                          "unknown_room");
    }
    double v = 0.0;
    if (Status st =
            Number(value, field, house.comfort.reference_min_c, house.comfort.reference_max_c, &v);
        !st.ok())
      return st;
    references->emplace_back(index, v);
  }
  return Status::Ok();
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

Status ParseForecast(const json& body, ForecastKind kind, const InputRanges& r, size_t max_points,
                     ParsedForecast* forecast) {
  if (Status st = Object(body, ""); !st.ok()) return st;
  *forecast = ParsedForecast();
  for (const auto& [key, value] : body.items()) {
    if (key == "issued_at") {
      if (Status st = Time(value, "/issued_at", &forecast->issued_at_s); !st.ok()) return st;
    } else if (key != "points") {
      return InvalidField(Pointer("", key), "unknown field '" + key + "'", "unknown_field");
    }
  }
  if (!body.contains("points") || !body["points"].is_array() || body["points"].empty()) {
    return InvalidField("/points", "must be a non-empty array",
                        body.contains("points") ? "wrong_type" : "missing");
  }
  const json& points = body["points"];
  if (points.size() > max_points) {
    return ResourceExhausted("at most " + std::to_string(max_points) + " points per forecast")
        .WithReason("too_many_points")
        .WithField("/points");
  }
  int64_t previous_s = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const std::string at = "/points/" + std::to_string(i);
    const json& p = points[i];
    if (Status st = Object(p, at); !st.ok()) return st;
    if (!p.contains("time")) {
      return InvalidField(at + "/time", "is required", "missing");
    }
    int64_t time_s = 0;
    double a = 0.0, b = 0.0;
    bool has_a = false, has_b = false;
    for (const auto& [key, value] : p.items()) {
      const std::string field = at + Pointer("", key);
      if (key == "time") {
        if (Status st = Time(value, field, &time_s); !st.ok()) return st;
      } else if (kind == ForecastKind::kWeather && key == "outdoor_temperature_c") {
        if (Status st =
                Number(value, field, r.outdoor_temperature_min_c, r.outdoor_temperature_max_c, &a);
            !st.ok())
          return st;
        has_a = true;
      } else if (kind == ForecastKind::kWeather && key == "solar_irradiance_w_m2") {
        if (Status st = Number(value, field, 0.0, r.solar_irradiance_max_w_m2, &b); !st.ok())
          return st;
        has_b = true;
      } else if (kind == ForecastKind::kPrices && key == "price_dkk_per_kwh") {
        if (Status st = Number(value, field, r.price_min_dkk_per_kwh, r.price_max_dkk_per_kwh, &a);
            !st.ok())
          return st;
        has_a = true;
      } else if (kind == ForecastKind::kPv && key == "pv_power_w") {
        if (Status st = Number(value, field, 0.0, r.pv_power_max_w, &a); !st.ok()) return st;
        has_a = true;
      } else {
        return InvalidField(field, "unknown field '" + key + "'", "unknown_field");
      }
    }
    const char* required = kind == ForecastKind::kWeather  ? "outdoor_temperature_c"
                           : kind == ForecastKind::kPrices ? "price_dkk_per_kwh"
                                                           : "pv_power_w";
    if (!has_a) {
      return InvalidField(at + "/" + required, "is required", "missing");
    }
    if (i > 0 && time_s <= previous_s) {
      return InvalidField(at + "/time", "points must be strictly increasing in time", "not_sorted");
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
  return Status::Ok();
}

StatusOr<int64_t> ParseStepRequest(const json& body) {
  if (Status st = Object(body, ""); !st.ok()) return st;
  for (const auto& [key, value] : body.items()) {
    if (key != "time") {
      return InvalidField(Pointer("", key), "unknown field '" + key + "'", "unknown_field");
    }
  }
  if (!body.contains("time")) {
    return InvalidField("/time", "is required", "missing");
  }
  int64_t time_s = 0;
  if (Status st = Time(body["time"], "/time", &time_s); !st.ok()) return st;
  return time_s;
}

}  // namespace heatmpc::service
