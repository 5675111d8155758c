// MQTT command messages (server/automation/mqtt_commands.h) through a Service with the default
// house and the fake engine: the input's first line is the topic, the rest the payload.
// Every message answers on P/H/result or P/H/error with JSON (or not at all for a topic
// that is not a command); an error reply is never a 5xx.

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "server/automation/mqtt_commands.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string topic, payload;
  heatmpc::fuzz::SplitFirstLine(heatmpc::fuzz::Text(data, size), &topic, &payload);
  heatmpc::fuzz::ServiceHarness& harness = heatmpc::fuzz::ServiceHarness::Next();
  const heatmpc::cli::MqttTopics topics;
  heatmpc::cli::MqttCommandLimits limits;
  limits.max_payload_bytes = 64 * 1024;
  const heatmpc::cli::MqttReply reply =
      heatmpc::cli::HandleCommand(harness.service(), topics, limits, topic, payload);
  if (reply.topic.empty()) {
    if (heatmpc::cli::IsCommandTopic(topics, topic)) {
      heatmpc::fuzz::Finding("a command topic got no reply");
    }
    return 0;
  }
  nlohmann::json answer;
  try {
    answer = nlohmann::json::parse(reply.payload);
  } catch (const nlohmann::json::exception& e) {
    heatmpc::fuzz::Finding(std::string("a reply that is not JSON: ") + e.what());
  }
  if (!reply.ok && answer.value("http_status", 0) >= 500) {
    heatmpc::fuzz::Finding("an error reply with a 5xx status: " + reply.payload);
  }
  return 0;
}
