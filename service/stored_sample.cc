#include "service/stored_sample.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

namespace heatmpc::service {
namespace {

using nlohmann::json;

constexpr int kVersion = 1;

// The scalar fields, in the order Measurement has them.
struct Scalar {
  const char* key;
  std::optional<double> Measurement::*field;
};
constexpr Scalar kScalars[] = {
    {"outdoor_temperature_k", &Measurement::outdoor_temperature_k},
    {"solar_irradiance_w_m2", &Measurement::solar_irradiance_w_m2},
    {"supply_temperature_k", &Measurement::supply_temperature_k},
    {"return_temperature_k", &Measurement::return_temperature_k},
    {"heat_pump_electric_power_w", &Measurement::heat_pump_electric_power_w},
    {"pv_power_w", &Measurement::pv_power_w},
};

StatusOr<double> Finite(const json& v, const std::string& where) {
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    return InvalidArgument("stored sample: " + where + " is not a finite number");
  }
  return v.get<double>();
}

StatusOr<Measurement> DecodeCurrent(const json& j, const HouseConfig& house) {
  Measurement m;
  const size_t n = house.rooms.size();
  m.room_temperature_k.assign(n, std::nullopt);
  m.valves_open.assign(n, std::nullopt);
  auto time = j.find("time_s");
  if (time == j.end() || !time->is_number_integer()) {
    return InvalidArgument("stored sample: time_s is not an integer");
  }
  m.time_s = time->get<int64_t>();
  if (auto rooms = j.find("rooms"); rooms != j.end()) {
    if (!rooms->is_object()) return InvalidArgument("stored sample: rooms is not an object");
    for (const auto& [id, room] : rooms->items()) {
      const int i = house.RoomIndex(id);
      if (i < 0) continue;  // a room the house no longer has
      if (!room.is_object()) return InvalidArgument("stored sample: rooms." + id);
      if (auto t = room.find("temperature_k"); t != room.end()) {
        StatusOr<double> v = Finite(*t, "rooms." + id + ".temperature_k");
        if (!v.ok()) return v.status();
        m.room_temperature_k[static_cast<size_t>(i)] = *v;
      }
      if (auto open = room.find("valve_open"); open != room.end()) {
        if (!open->is_boolean()) {
          return InvalidArgument("stored sample: rooms." + id + ".valve_open is not a boolean");
        }
        m.valves_open[static_cast<size_t>(i)] = open->get<bool>();
      }
    }
  }
  for (const Scalar& s : kScalars) {
    auto v = j.find(s.key);
    if (v == j.end()) continue;
    StatusOr<double> value = Finite(*v, s.key);
    if (!value.ok()) return value.status();
    m.*(s.field) = *value;
  }
  return m;
}

// The REST body as 0.1-0.2 stored it.
StatusOr<Measurement> DecodeRestBody(json j, const HouseConfig& house, const InputRanges& ranges) {
  if (j.is_object()) {
    for (const char* key : {"room_temperatures_c", "valves_open"}) {
      auto rooms = j.find(key);
      if (rooms == j.end() || !rooms->is_object()) continue;
      for (auto room = rooms->begin(); room != rooms->end();) {
        room = house.RoomIndex(room.key()) < 0 ? rooms->erase(room) : std::next(room);
      }
    }
  }
  std::vector<Measurement> samples;
  std::vector<std::string> pointers;
  if (Status s = ParseMeasurements(j, house, ranges, 1, &samples, &pointers); !s.ok()) return s;
  return samples.front();
}

}  // namespace

std::string EncodeStoredSample(const Measurement& m, const HouseConfig& house) {
  json j = {{"stored_sample", kVersion}, {"time_s", m.time_s}};
  json rooms = json::object();
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    json room = json::object();
    if (i < m.room_temperature_k.size() && m.room_temperature_k[i]) {
      room["temperature_k"] = *m.room_temperature_k[i];
    }
    if (i < m.valves_open.size() && m.valves_open[i]) room["valve_open"] = *m.valves_open[i];
    if (!room.empty()) rooms[house.rooms[i].id] = std::move(room);
  }
  if (!rooms.empty()) j["rooms"] = std::move(rooms);
  for (const Scalar& s : kScalars) {
    if (m.*(s.field)) j[s.key] = *(m.*(s.field));
  }
  return j.dump();
}

StatusOr<Measurement> DecodeStoredSample(const std::string& body, const HouseConfig& house,
                                         const InputRanges& ranges) {
  json j = json::parse(body, nullptr, false);
  if (j.is_discarded()) return InvalidArgument("stored sample: not JSON");
  if (j.is_object() && j.contains("stored_sample")) {
    const json& version = j.at("stored_sample");
    if (!version.is_number_integer() || version.get<int>() != kVersion) {
      return InvalidArgument("stored sample: version " + version.dump() +
                             " is not one this build reads (1)");
    }
    return DecodeCurrent(j, house);
  }
  return DecodeRestBody(std::move(j), house, ranges);
}

}  // namespace heatmpc::service
