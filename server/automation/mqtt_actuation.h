#pragma once
// The actuation topics (docs/home-automation.md, "Actuation"): one retained topic per output
// of the house's actuation profile, so a Home Assistant blueprint or a Node-RED flow can
// forward each to a relay, a number or a thermostat without parsing JSON. With prefix P and
// house H, under P/H/actuation/:
//   heat_pump/enable                 ON | OFF     (supply_setpoint, enable_relay)
//   heat_pump/supply_temperature_c   33.0         (supply_setpoint)
//   heat_pump/curve_offset_k         2.0          (heating_curve_offset)
//   heat_pump/curve_supply_c         31.0         (heating_curve_offset; absent when unknown)
//   heat_pump/sg_ready_state         1 | 2 | 3 | 4 (sg_ready)
//   heat_pump/relay_1, relay_2       ON | OFF     (sg_ready: 1 = ON:OFF, 2 = OFF:OFF,
//                                                  3 = OFF:ON, 4 = ON:ON)
//   rooms/R/valve                    ON | OFF     (relays)
//   rooms/R/target_c                 23.0         (room_thermostats)
// The payloads are those of the "actuation" block of P/H/setpoints (service/wire_actuation.h),
// so topics and REST cannot disagree.
//
// Thread-safety: pure functions.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "server/automation/mqtt_topics.h"

namespace heatmpc::cli {

struct MqttMessage {
  std::string topic;
  std::string payload;
};

// The actuation topics and payloads of one setpoints "actuation" block.
std::vector<MqttMessage> ActuationMessages(const MqttTopics& topics, const std::string& house_id,
                                           const nlohmann::json& actuation);

// Every topic the bridge publishes, with '+' for the house and room levels (MQTT wildcard
// syntax): the outputs, the replies and the actuation topics of every profile.
std::vector<std::string> PublishedTopicPatterns(const MqttTopics& topics);
// Every command topic the bridge subscribes to, likewise.
std::vector<std::string> CommandTopicPatterns(const MqttTopics& topics);
// True when topic matches pattern level by level ('+' one level, '#' the rest).
bool TopicMatches(const std::string& pattern, const std::string& topic);

}  // namespace heatmpc::cli
