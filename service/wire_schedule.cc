#include "service/wire_schedule.h"

#include <cmath>
#include <cstdio>

#include "core/common/time.h"
#include "core/common/units.h"
#include "service/wire_input.h"

namespace heatmpc::service {
namespace {

using nlohmann::json;

Status Reference(const json& value, const std::string& field, const HouseConfig& house,
                 double* reference_c) {
  if (!value.is_number()) return InvalidField(field, "must be a number", "wrong_type");
  const double v = value.get<double>();
  if (!std::isfinite(v)) return InvalidField(field, "must be finite", "not_finite");
  if (v < house.comfort.reference_min_c || v > house.comfort.reference_max_c) {
    char text[160];
    std::snprintf(text, sizeof text, "%g is outside the house's comfort range [%g, %g]", v,
                  house.comfort.reference_min_c, house.comfort.reference_max_c);
    return InvalidField(field, text, "out_of_range");
  }
  *reference_c = v;
  return Status::Ok();
}

Status OnlyFields(const json& object, const std::string& field,
                  std::initializer_list<const char*> known) {
  for (const auto& [key, value] : object.items()) {
    bool found = false;
    for (const char* k : known) found = found || key == k;
    if (!found) {
      return InvalidField(JsonPointer(field, key), "unknown field '" + key + "'", "unknown_field");
    }
  }
  return Status::Ok();
}

// "HH:MM", 00:00..23:59, two digits each.
Status TimeOfDay(const json& value, const std::string& field, int* minute_of_day) {
  const char* what = "must be a local time of day \"HH:MM\" from 00:00 to 23:59";
  if (!value.is_string()) return InvalidField(field, what, "wrong_type");
  const std::string& t = value.get_ref<const std::string&>();
  auto digit = [&](size_t i) { return t[i] >= '0' && t[i] <= '9'; };
  if (t.size() != 5 || t[2] != ':' || !digit(0) || !digit(1) || !digit(3) || !digit(4)) {
    return InvalidField(field, what, "bad_time_of_day");
  }
  const int hour = (t[0] - '0') * 10 + (t[1] - '0'), minute = (t[3] - '0') * 10 + (t[4] - '0');
  if (hour > 23 || minute > 59) return InvalidField(field, what, "bad_time_of_day");
  *minute_of_day = hour * 60 + minute;
  return Status::Ok();
}

Status Days(const json& value, const std::string& field, int* weekdays) {
  const char* what = "must be a non-empty list of distinct days from \"mon\" ... \"sun\"";
  if (!value.is_array() || value.empty()) return InvalidField(field, what, "wrong_type");
  int bits = 0;
  for (size_t k = 0; k < value.size(); ++k) {
    const std::string item = JsonPointer(field, std::to_string(k));
    const int d = value[k].is_string() ? WeekdayFromName(value[k].get<std::string>()) : -1;
    if (d < 0)
      return InvalidField(item, "must be one of mon, tue, wed, thu, fri, sat, sun", "bad_day");
    if (bits & (1 << d)) return InvalidField(item, "names a day twice", "duplicate_day");
    bits |= 1 << d;
  }
  *weekdays = bits;
  return Status::Ok();
}

std::string TimeOfDayText(int minute_of_day) {
  char text[32];
  std::snprintf(text, sizeof text, "%02d:%02d", minute_of_day / 60, minute_of_day % 60);
  return text;
}

}  // namespace

Status ParseSchedule(const json& body, const HouseConfig& house, ReferenceSchedule* schedule) {
  if (!body.is_object()) return InvalidField("", "the body must be a JSON object", "wrong_type");
  if (Status s = OnlyFields(body, "", {"rooms"}); !s.ok()) return s;
  if (!body.contains("rooms")) return InvalidField("/rooms", "is required", "missing");
  const json& rooms = body["rooms"];
  if (!rooms.is_object()) return InvalidField("/rooms", "must be an object", "wrong_type");
  std::vector<std::vector<ScheduleSwitch>> parsed(house.rooms.size());
  for (const auto& [room, points] : rooms.items()) {
    const std::string field = JsonPointer("/rooms", room);
    const int index = house.RoomIndex(room);
    if (index < 0) {
      return InvalidField(field, "house '" + house.id + "' has no room '" + room + "'",
                          "unknown_room");
    }
    if (!points.is_array()) {
      return InvalidField(field, "must be a list of {days, time, reference_c}", "wrong_type");
    }
    if (points.size() > kMaxSwitchPointsPerRoom) {
      return InvalidField(field,
                          "more than " + std::to_string(kMaxSwitchPointsPerRoom) + " switch points",
                          "too_many_points");
    }
    std::vector<ScheduleSwitch>& out = parsed[index];
    for (size_t j = 0; j < points.size(); ++j) {
      const std::string entry = JsonPointer(field, std::to_string(j));
      const json& p = points[j];
      if (!p.is_object()) return InvalidField(entry, "must be an object", "wrong_type");
      if (Status s = OnlyFields(p, entry, {"days", "time", "reference_c"}); !s.ok()) return s;
      for (const char* key : {"days", "time", "reference_c"}) {
        if (!p.contains(key))
          return InvalidField(JsonPointer(entry, key), "is required", "missing");
      }
      ScheduleSwitch sw;
      double reference_c = 0.0;
      if (Status s = Days(p["days"], JsonPointer(entry, "days"), &sw.weekdays); !s.ok()) return s;
      if (Status s = TimeOfDay(p["time"], JsonPointer(entry, "time"), &sw.minute_of_day); !s.ok())
        return s;
      if (Status s =
              Reference(p["reference_c"], JsonPointer(entry, "reference_c"), house, &reference_c);
          !s.ok())
        return s;
      sw.reference_k = KelvinFromCelsius(reference_c);
      for (const ScheduleSwitch& earlier : out) {
        if ((earlier.weekdays & sw.weekdays) != 0 && earlier.minute_of_day == sw.minute_of_day) {
          return InvalidField(JsonPointer(entry, "time"),
                              "another entry of this room switches on one of these days at " +
                                  TimeOfDayText(sw.minute_of_day),
                              "duplicate_switch_point");
        }
      }
      out.push_back(sw);
    }
  }
  schedule->rooms = std::move(parsed);
  return Status::Ok();
}

Status ParseAway(const json& body, const HouseConfig& house, AwayOverride* away) {
  if (!body.is_object()) return InvalidField("", "the body must be a JSON object", "wrong_type");
  if (Status s = OnlyFields(body, "", {"until", "reference_c", "rooms"}); !s.ok()) return s;
  for (const char* key : {"until", "reference_c"}) {
    if (!body.contains(key)) return InvalidField(JsonPointer("", key), "is required", "missing");
  }
  AwayOverride out;
  const json& until = body["until"];
  std::optional<int64_t> until_s =
      until.is_string() ? ParseTime(until.get<std::string>()) : std::nullopt;
  if (!until_s) {
    return InvalidField("/until", "must be an ISO-8601 time with Z or an offset", "bad_time");
  }
  out.until_s = *until_s;
  double reference_c = 0.0;
  if (Status s = Reference(body["reference_c"], "/reference_c", house, &reference_c); !s.ok()) {
    return s;
  }
  out.reference_k = KelvinFromCelsius(reference_c);
  if (body.contains("rooms")) {
    const json& rooms = body["rooms"];
    if (!rooms.is_array() || rooms.empty()) {
      return InvalidField("/rooms", "must be a non-empty list of room ids (absent: every room)",
                          "wrong_type");
    }
    for (size_t k = 0; k < rooms.size(); ++k) {
      const std::string field = JsonPointer("/rooms", std::to_string(k));
      if (!rooms[k].is_string()) return InvalidField(field, "must be a room id", "wrong_type");
      const std::string id = rooms[k].get<std::string>();
      const int index = house.RoomIndex(id);
      if (index < 0) {
        return InvalidField(field, "house '" + house.id + "' has no room '" + id + "'",
                            "unknown_room");
      }
      if (out.Covers(index) && !out.rooms.empty()) {
        return InvalidField(field, "names room '" + id + "' twice", "duplicate_room");
      }
      out.rooms.push_back(index);
    }
  }
  *away = std::move(out);
  return Status::Ok();
}

json ScheduleJson(const ReferenceSchedule& schedule, const HouseConfig& house) {
  json rooms = json::object();
  for (size_t i = 0; i < schedule.rooms.size() && i < house.rooms.size(); ++i) {
    if (schedule.rooms[i].empty()) continue;
    json points = json::array();
    for (const ScheduleSwitch& p : schedule.rooms[i]) {
      json days = json::array();
      for (int d = 0; d < 7; ++d) {
        if (p.weekdays & (1 << d)) days.push_back(WeekdayName(d));
      }
      points.push_back({{"days", days},
                        {"time", TimeOfDayText(p.minute_of_day)},
                        {"reference_c", CelsiusForOutput(p.reference_k)}});
    }
    rooms[house.rooms[i].id] = points;
  }
  return {{"rooms", rooms}};
}

json AwayJson(const AwayOverride& away, const HouseConfig& house) {
  json out = {{"until", FormatTime(away.until_s)},
              {"reference_c", CelsiusForOutput(away.reference_k)}};
  if (!away.rooms.empty()) {
    json rooms = json::array();
    for (int i : away.rooms) rooms.push_back(house.rooms[i].id);
    out["rooms"] = rooms;
  }
  return out;
}

}  // namespace heatmpc::service
