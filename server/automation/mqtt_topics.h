#pragma once
// The MQTT topic layout of heatmpc (docs/home-automation.md). With prefix P (default
// "heatmpc") and house H:
//   P/status                         availability: "online", the last will "offline" (retained)
//   P/H/setpoints, P/H/budget,       the REST bodies of GET .../setpoints, budget, state,
//   P/H/state, P/H/references        references (retained, QoS 0, republished at reconnect)
//   P/H/grid_limits                  GET .../grid-limits: the pushed limits and those in force
//   P/H/kpis                         GET .../kpis over the house clock's UTC day so far
//   P/H/step                         {"time", "source", "reason", "stale", "notes"}
//   P/H/measurements                 in: the body of POST .../measurements
//   P/H/references/set               in: the body of PUT .../references
//   P/H/rooms/R/reference/set        in: one room's reference as a bare number ("21.5")
//   P/H/forecasts/K/set              in: the body of PUT .../forecasts/K (weather, prices, pv)
//   P/H/mode/set                     in: shadow | active (bare, as Home Assistant's select sends)
//   P/H/grid_limits/set              in: the body of PUT .../grid-limits
//   P/H/actuation/...                out: one retained topic per actuation output
//                                    (server/automation/mqtt_actuation.h)
//   P/H/result                       out: what a command did ({"topic", ...the REST body})
//   P/H/error                        out: {"topic", "http_status", "error": REST's error}
//
// Thread-safety: a plain value.

#include <string>
#include <vector>

namespace heatmpc::cli {

struct MqttTopics {
  std::string prefix = "heatmpc";

  std::string Availability() const { return prefix + "/status"; }
  std::string House(const std::string& house_id, const std::string& leaf) const {
    return prefix + "/" + house_id + "/" + leaf;
  }
  std::string RoomReferenceSet(const std::string& house_id, const std::string& room_id) const {
    return prefix + "/" + house_id + "/rooms/" + room_id + "/reference/set";
  }
};

// True when text can stand as one topic level: not empty, no '/', '+', '#' or NUL.
// The levels of a topic, "a/b/c" -> {"a", "b", "c"} (an empty level stays: "a//b").
inline std::vector<std::string> TopicLevels(const std::string& text) {
  std::vector<std::string> levels;
  size_t start = 0;
  while (true) {
    const size_t slash = text.find('/', start);
    levels.push_back(text.substr(start, slash - start));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return levels;
}

inline bool IsTopicLevel(const std::string& text) {
  if (text.empty()) return false;
  for (char c : text) {
    if (c == '/' || c == '+' || c == '#' || c == '\0') return false;
  }
  return true;
}

}  // namespace heatmpc::cli
