#include "server/automation/mqtt_actuation.h"

namespace heatmpc::cli {
namespace {

using nlohmann::json;

std::string OnOff(const json& value) { return value.get<bool>() ? "ON" : "OFF"; }

}  // namespace

std::vector<MqttMessage> ActuationMessages(const MqttTopics& topics, const std::string& house_id,
                                           const json& actuation) {
  std::vector<MqttMessage> out;
  const std::string base = topics.House(house_id, "actuation/");
  auto add = [&](const std::string& leaf, const std::string& payload) {
    out.push_back({base + leaf, payload});
  };
  const json& hp = actuation.at("heat_pump");
  const std::string profile = hp.at("profile").get<std::string>();
  if (profile == "supply_setpoint") {
    add("heat_pump/enable", OnOff(hp.at("on")));
    add("heat_pump/supply_temperature_c", hp.at("supply_temperature_c").dump());
  } else if (profile == "heating_curve_offset") {
    add("heat_pump/curve_offset_k", hp.at("offset_k").dump());
    if (!hp.at("curve_supply_c").is_null()) {
      add("heat_pump/curve_supply_c", hp.at("curve_supply_c").dump());
    }
  } else if (profile == "sg_ready") {
    add("heat_pump/sg_ready_state", hp.at("state").dump());
    add("heat_pump/relay_1", OnOff(hp.at("relay_1")));
    add("heat_pump/relay_2", OnOff(hp.at("relay_2")));
  } else if (profile == "enable_relay") {
    add("heat_pump/enable", OnOff(hp.at("on")));
  }
  const json& valves = actuation.at("valves");
  const bool thermostats = valves.at("profile") == "room_thermostats";
  for (const auto& [room, command] : valves.at("rooms").items()) {
    // A room id that cannot be a topic level is not bridged (as a house id is not).
    if (!IsTopicLevel(room)) continue;
    if (thermostats) {
      add("rooms/" + room + "/target_c", command.at("target_c").dump());
    } else {
      add("rooms/" + room + "/valve", OnOff(command.at("on")));
    }
  }
  return out;
}

std::vector<std::string> PublishedTopicPatterns(const MqttTopics& topics) {
  std::vector<std::string> out = {topics.Availability()};
  for (const char* leaf :
       {"setpoints", "budget", "state", "references", "grid_limits", "kpis", "step", "result",
        "error", "actuation/heat_pump/enable", "actuation/heat_pump/supply_temperature_c",
        "actuation/heat_pump/curve_offset_k", "actuation/heat_pump/curve_supply_c",
        "actuation/heat_pump/sg_ready_state", "actuation/heat_pump/relay_1",
        "actuation/heat_pump/relay_2", "actuation/rooms/+/valve", "actuation/rooms/+/target_c"}) {
    out.push_back(topics.House("+", leaf));
  }
  return out;
}

std::vector<std::string> CommandTopicPatterns(const MqttTopics& topics) {
  std::vector<std::string> out;
  for (const char* leaf : {"measurements", "references/set", "rooms/+/reference/set",
                           "forecasts/+/set", "mode/set", "grid_limits/set"}) {
    out.push_back(topics.House("+", leaf));
  }
  return out;
}

bool TopicMatches(const std::string& pattern, const std::string& topic) {
  const std::vector<std::string> p = TopicLevels(pattern), t = TopicLevels(topic);
  for (size_t i = 0; i < p.size(); ++i) {
    if (p[i] == "#") return true;
    if (i >= t.size()) return false;
    if (p[i] != "+" && p[i] != t[i]) return false;
  }
  return p.size() == t.size();
}

}  // namespace heatmpc::cli
