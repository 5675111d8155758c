// Home Assistant discovery messages of the default house (server/automation/home_assistant.h); the
// integration test checks them against HA's documented schema on a real broker.
#include "server/automation/home_assistant.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "tests/support/test_house.h"

namespace heatmpc::cli {
namespace {

TEST(HomeAssistant, OneDevicePerHouseAClimateEntityPerRoomAndUniqueIds) {
  const HouseConfig& house = testing::DefaultHouse();
  const auto messages = HomeAssistantDiscovery(house, MqttTopics{}, "homeassistant", "0.1.0");
  std::set<std::string> ids, topics;
  int climates = 0;
  for (const DiscoveryMessage& m : messages) {
    EXPECT_TRUE(ids.insert(m.payload["unique_id"].get<std::string>()).second) << m.topic;
    EXPECT_TRUE(topics.insert(m.topic).second) << m.topic;
    EXPECT_EQ(m.payload["device"]["identifiers"][0], "heatmpc_default");
    EXPECT_EQ(m.payload["availability_topic"], "heatmpc/status");
    EXPECT_EQ(m.topic.rfind("homeassistant/", 0), 0u);
    if (m.topic.find("/climate/") != std::string::npos) ++climates;
  }
  EXPECT_EQ(climates, static_cast<int>(house.rooms.size()));
  const auto climate = std::find_if(messages.begin(), messages.end(), [](const auto& m) {
    return m.topic == "homeassistant/climate/heatmpc_default/0_1_climate/config";
  });
  ASSERT_NE(climate, messages.end());
  EXPECT_EQ(climate->payload["temperature_command_topic"],
            "heatmpc/default/rooms/0.1/reference/set");
  EXPECT_EQ(climate->payload["min_temp"], house.comfort.reference_min_c);
  EXPECT_EQ(climate->payload["current_temperature_template"],
            "{{ value_json.rooms['0.1'].temperature_c if value_json.last_room_measurement else "
            "None }}");
}

// Today's savings against the thermostat estimate, None (unknown) while the KPIs have none.
TEST(HomeAssistant, TodaysSavingsReadTheThermostatEstimateOfTheKpis) {
  const auto messages =
      HomeAssistantDiscovery(testing::DefaultHouse(), MqttTopics{}, "homeassistant", "0.1.0");
  const auto savings = std::find_if(messages.begin(), messages.end(), [](const auto& m) {
    return m.topic.find("savings_today") != std::string::npos;
  });
  ASSERT_NE(savings, messages.end());
  EXPECT_EQ(savings->payload["state_topic"], "heatmpc/default/kpis");
  EXPECT_EQ(savings->payload["device_class"], "monetary");
  EXPECT_EQ(savings->payload["value_template"],
            "{{ value_json.thermostat_estimate.savings_dkk if value_json.thermostat_estimate "
            "else None }}");
}

TEST(HomeAssistant, IdsAreSafeForTopics) {
  EXPECT_EQ(DiscoveryId("0.1"), "0_1");
  EXPECT_EQ(DiscoveryId("my house/2"), "my_house_2");
  EXPECT_EQ(DiscoveryId(""), "_");
  EXPECT_FALSE(IsTopicLevel("a/b"));
  EXPECT_FALSE(IsTopicLevel("a+"));
  EXPECT_TRUE(IsTopicLevel("default"));
}

}  // namespace
}  // namespace heatmpc::cli
