// The Home Assistant blueprints (examples/home-assistant/) and the Node-RED actuation flow
// (examples/node-red/actuation-flow.json) use only topics heatmpc has: each blueprint parses
// as YAML with the blueprint schema (tests/examples/blueprint_topics.py, python3-yaml), each
// topic it triggers on is one the bridge publishes and each it publishes to one the bridge
// subscribes to (server/automation/mqtt_actuation.h), so renaming a topic on either side fails
// here. Every actuation output has a blueprint and a Node-RED route forwarding it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "server/automation/mqtt_actuation.h"

namespace heatmpc::cli {
namespace {

const std::string kSource = HEATMPC_SOURCE_DIR;

bool Listed(const std::vector<std::string>& patterns, const std::string& topic) {
  // The blueprints' topics carry '+' for house and room: the same text as the bridge's
  // pattern, or a concrete level where the pattern has '+'.
  return std::any_of(patterns.begin(), patterns.end(),
                     [&](const std::string& p) { return p == topic || TopicMatches(p, topic); });
}

// The actuation outputs a user forwards to a device. Not curve_supply_c (information: the
// pump makes that supply itself) nor sg_ready_state (the device takes relay_1 and relay_2).
std::vector<std::string> Outputs() {
  std::vector<std::string> out;
  for (const std::string& p : PublishedTopicPatterns(MqttTopics{})) {
    if (p.find("/actuation/") == std::string::npos) continue;
    if (p.find("curve_supply_c") != std::string::npos) continue;
    if (p.find("sg_ready_state") != std::string::npos) continue;
    out.push_back(p);
  }
  return out;
}

TEST(Blueprints, ParseAndUseOnlyTopicsTheBridgeHas) {
  const std::string command = "python3 " + kSource + "/tests/examples/blueprint_topics.py " +
                              kSource + "/examples/home-assistant 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string text;
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe)) text += buffer;
  ASSERT_EQ(pclose(pipe), 0) << text;

  const MqttTopics topics;
  const auto published = PublishedTopicPatterns(topics);
  const auto commands = CommandTopicPatterns(topics);
  std::set<std::string> subscribed, files;
  int publishes = 0;
  std::istringstream lines(text);
  std::string kind, topic, file;
  while (lines >> kind >> topic >> file) {
    files.insert(file);
    if (kind == "sub") {
      EXPECT_TRUE(Listed(published, topic)) << file << " triggers on " << topic;
      subscribed.insert(topic);
    } else {
      ASSERT_EQ(kind, "pub") << text;
      EXPECT_TRUE(Listed(commands, topic)) << file << " publishes to " << topic;
      ++publishes;
    }
  }
  EXPECT_GE(files.size(), 6u) << text;
  EXPECT_GE(publishes, 1) << "no blueprint posts measurements";
  for (const std::string& output : Outputs()) {
    EXPECT_TRUE(subscribed.count(output)) << "no blueprint forwards " << output;
  }
}

TEST(NodeRedActuationFlow, RoutesEveryOutputFromTopicsTheBridgePublishes) {
  std::ifstream in(kSource + "/examples/node-red/actuation-flow.json");
  ASSERT_TRUE(in) << "examples/node-red/actuation-flow.json";
  const nlohmann::json flow = nlohmann::json::parse(in);
  const auto published = PublishedTopicPatterns(MqttTopics{});
  std::set<std::string> subscribed;
  std::map<std::string, std::string> type_of;
  for (const auto& node : flow) type_of[node["id"]] = node["type"];
  int comments = 0;
  for (const auto& node : flow) {
    if (node["type"] == "comment") ++comments;
    if (node["type"] != "mqtt in") continue;
    const std::string topic = node["topic"];
    EXPECT_TRUE(Listed(published, topic)) << node["name"] << ": " << topic;
    subscribed.insert(topic);
    // Each route ends in an mqtt out node (the user's device), through one function.
    ASSERT_EQ(node["wires"].size(), 1u);
    for (const auto& next : node["wires"][0]) {
      ASSERT_EQ(type_of[next], "function") << node["name"];
      const auto fn = std::find_if(flow.begin(), flow.end(),
                                   [&](const nlohmann::json& n) { return n["id"] == next; });
      ASSERT_EQ((*fn)["wires"][0].size(), 1u);
      EXPECT_EQ(type_of[(*fn)["wires"][0][0]], "mqtt out") << (*fn)["name"];
    }
  }
  for (const std::string& output : Outputs()) {
    EXPECT_TRUE(subscribed.count(output)) << "no route for " << output;
  }
  EXPECT_EQ(comments, 6) << "one comment node per profile";
}

}  // namespace
}  // namespace heatmpc::cli
