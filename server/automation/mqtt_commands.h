#pragma once
// What the MQTT bridge does with one message on a command topic (server/automation/mqtt_topics.h),
// apart from the broker: the same service calls and the same wire parsing and validation
// as the REST handlers (service/wire_input.h), the same error mapping (api::ErrorFromStatus),
// so MQTT and REST can never disagree. Bad input stores nothing and answers on P/H/error
// with REST's error body; a command that succeeds answers on P/H/result.
//
// Thread-safety: HandleCommand may run on any thread; the service serialises each house's
// writes itself.

#include <cstddef>
#include <string>
#include <vector>

#include "server/automation/mqtt_topics.h"
#include "service/service.h"

namespace heatmpc::cli {

struct MqttCommandLimits {
  size_t max_payload_bytes = 1 << 20;  // as REST's --max-body-bytes; more is 413 too_large
};

struct MqttReply {
  std::string topic;    // P/H/result or P/H/error
  std::string payload;  // JSON
  bool ok = false;      // false: an error reply (nothing was stored)
};

// True when topic is one of the command topics under topics.prefix.
bool IsCommandTopic(const MqttTopics& topics, const std::string& topic);

// Runs the command; the reply is empty (topic "") for a topic that names no house level
// at all (nothing can be answered there).
MqttReply HandleCommand(service::Service* service, const MqttTopics& topics,
                        const MqttCommandLimits& limits, const std::string& topic,
                        const std::string& payload);

}  // namespace heatmpc::cli
