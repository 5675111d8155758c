#pragma once
// Home Assistant MQTT discovery (docs/home-automation.md): one device per house, and per
// room a climate entity (target = the room's reference, current = its estimated
// temperature, action heating/idle from its valve) plus sensors for the estimated room and
// floor temperatures and a binary sensor for the valve; per house the heat pump (on/off),
// the supply temperature setpoint, the hour's planned heat and electric power and price,
// the plan's expected cost, today's energy, cost and discomfort, and the step's source and
// reason; the outputs of the house's actuation profile (docs/home-automation.md,
// "Actuation": relay or thermostat target per room, the heat pump's enable, supply, curve
// offset or SG-Ready state and relays) as sensors a blueprint can forward; and a select for
// shadow/active mode (command topic P/H/mode/set). Every entity's state comes from the retained
// topics of server/automation/mqtt_topics.h, so what Home Assistant shows is exactly what REST
// serves.
//
// Units and device classes are those Home Assistant's sensor documentation lists (°C with
// device_class temperature, W with power, kWh with energy and state_class total_increasing,
// DKK with monetary and no state_class measurement).
//
// Thread-safety: a pure function.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/house/house.h"
#include "server/automation/mqtt_topics.h"

namespace heatmpc::cli {

struct DiscoveryMessage {
  std::string topic;       // <discovery_prefix>/<component>/heatmpc_<house>/<object>/config
  nlohmann::json payload;  // published retained
};

// An id made safe for discovery topics and unique ids: [A-Za-z0-9_-], others become '_'.
std::string DiscoveryId(const std::string& text);

std::vector<DiscoveryMessage> HomeAssistantDiscovery(const HouseConfig& house,
                                                     const MqttTopics& topics,
                                                     const std::string& discovery_prefix,
                                                     const std::string& version);

}  // namespace heatmpc::cli
