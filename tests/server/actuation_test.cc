// The actuation outputs (docs/home-automation.md, "Actuation"): the setpoints' "actuation"
// block (service/wire_actuation.h), its MQTT topics (server/automation/mqtt_actuation.h),
// shadow/active mode over MQTT, Home Assistant's string states as measurements, and the
// discovery entities that carry the outputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include "core/common/units.h"
#include "server/automation/home_assistant.h"
#include "server/automation/mqtt_actuation.h"
#include "server/automation/mqtt_commands.h"
#include "service/wire_actuation.h"
#include "tests/api/api_fixture.h"
#include "tests/support/test_house.h"

namespace heatmpc::testing {
namespace {

using nlohmann::json;

Setpoints PlainSetpoints(const HouseConfig& house) {
  Setpoints sp;
  sp.heat_pump_on = true;
  sp.supply_temperature_k = KelvinFromCelsius(33.0);
  sp.valves_open.assign(house.rooms.size(), false);
  sp.valves_open[0] = true;
  return sp;
}

std::map<std::string, std::string> Messages(const HouseConfig& house, const Setpoints& sp) {
  std::map<std::string, std::string> out;
  for (const cli::MqttMessage& m :
       cli::ActuationMessages(cli::MqttTopics{}, house.id, service::ActuationJson(sp, house))) {
    EXPECT_TRUE(out.emplace(m.topic, m.payload).second) << m.topic;
  }
  return out;
}

TEST(Actuation, NothingFilledGivesTheDefaultProfileFromThePlainSetpoints) {
  const HouseConfig& house = DefaultHouse();
  const json a = service::ActuationJson(PlainSetpoints(house), house);
  EXPECT_EQ(a["heat_pump"],
            json({{"profile", "supply_setpoint"}, {"on", true}, {"supply_temperature_c", 33.0}}));
  EXPECT_EQ(a["valves"]["profile"], "relays");
  ASSERT_EQ(a["valves"]["rooms"].size(), house.rooms.size());
  EXPECT_EQ(a["valves"]["rooms"][house.rooms[0].id], json({{"on", true}}));
  EXPECT_EQ(a["valves"]["rooms"][house.rooms[1].id], json({{"on", false}}));
  const auto m = Messages(house, PlainSetpoints(house));
  EXPECT_EQ(m.at("heatmpc/default/actuation/heat_pump/enable"), "ON");
  EXPECT_EQ(m.at("heatmpc/default/actuation/heat_pump/supply_temperature_c"), "33.0");
  EXPECT_EQ(m.at("heatmpc/default/actuation/rooms/" + house.rooms[0].id + "/valve"), "ON");
  EXPECT_EQ(m.at("heatmpc/default/actuation/rooms/" + house.rooms[1].id + "/valve"), "OFF");
  EXPECT_EQ(m.size(), 2 + house.rooms.size());
}

TEST(Actuation, SgReadyStatesDriveTheTwoRelays) {
  HouseConfig house = DefaultHouse();
  house.actuation.heat_pump = HeatPumpActuation::kSgReady;
  // BWP: 1 = 1:0 (lock), 2 = 0:0, 3 = 0:1, 4 = 1:1.
  const std::pair<std::string, std::string> relays[] = {
      {"ON", "OFF"}, {"OFF", "OFF"}, {"OFF", "ON"}, {"ON", "ON"}};
  for (int state = 1; state <= 4; ++state) {
    Setpoints sp = PlainSetpoints(house);
    sp.actuation.sg_ready_state = state;
    const json hp = service::ActuationJson(sp, house)["heat_pump"];
    EXPECT_EQ(hp["profile"], "sg_ready");
    EXPECT_EQ(hp["state"], state);
    EXPECT_EQ(hp["relay_1"], relays[state - 1].first == "ON");
    EXPECT_EQ(hp["relay_2"], relays[state - 1].second == "ON");
    const auto m = Messages(house, sp);
    EXPECT_EQ(m.at("heatmpc/default/actuation/heat_pump/sg_ready_state"), std::to_string(state));
    EXPECT_EQ(m.at("heatmpc/default/actuation/heat_pump/relay_1"), relays[state - 1].first);
    EXPECT_EQ(m.at("heatmpc/default/actuation/heat_pump/relay_2"), relays[state - 1].second);
    // Only the profile's topics: no supply setpoint to act on by mistake.
    EXPECT_EQ(m.count("heatmpc/default/actuation/heat_pump/supply_temperature_c"), 0u);
    EXPECT_EQ(m.count("heatmpc/default/actuation/heat_pump/enable"), 0u);
  }
}

TEST(Actuation, CurveOffsetEnableRelayAndThermostats) {
  HouseConfig house = DefaultHouse();
  house.actuation.heat_pump = HeatPumpActuation::kHeatingCurveOffset;
  house.actuation.valves = ValveActuation::kRoomThermostats;
  Setpoints sp = PlainSetpoints(house);
  sp.actuation.curve_offset_k = 2.0;
  sp.actuation.curve_supply_k = KelvinFromCelsius(31.0);
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    sp.actuation.thermostat_target_k.push_back(KelvinFromCelsius(i == 0 ? 23.0 : 18.0));
  }
  json a = service::ActuationJson(sp, house);
  EXPECT_EQ(
      a["heat_pump"],
      json({{"profile", "heating_curve_offset"}, {"offset_k", 2.0}, {"curve_supply_c", 31.0}}));
  EXPECT_EQ(a["valves"]["profile"], "room_thermostats");
  EXPECT_EQ(a["valves"]["rooms"][house.rooms[0].id], json({{"target_c", 23.0}}));
  auto m = Messages(house, sp);
  EXPECT_EQ(m.at("heatmpc/default/actuation/heat_pump/curve_offset_k"), "2.0");
  EXPECT_EQ(m.at("heatmpc/default/actuation/heat_pump/curve_supply_c"), "31.0");
  EXPECT_EQ(m.at("heatmpc/default/actuation/rooms/" + house.rooms[0].id + "/target_c"), "23.0");
  EXPECT_EQ(m.count("heatmpc/default/actuation/rooms/" + house.rooms[0].id + "/valve"), 0u);

  house.actuation.heat_pump = HeatPumpActuation::kEnableRelay;
  sp = PlainSetpoints(house);
  sp.actuation.heat_pump_enable = false;  // the loop's command wins over heat_pump_on
  a = service::ActuationJson(sp, house);
  EXPECT_EQ(a["heat_pump"], json({{"profile", "enable_relay"}, {"on", false}}));
  m = Messages(house, sp);
  EXPECT_EQ(m.at("heatmpc/default/actuation/heat_pump/enable"), "OFF");
  // The thermostats' targets were not filled: the rooms fall back to relays.
  EXPECT_EQ(a["valves"]["profile"], "relays");
}

TEST(Actuation, EveryPublishedActuationTopicIsInTheBridgesList) {
  const cli::MqttTopics topics;
  const auto patterns = cli::PublishedTopicPatterns(topics);
  auto listed = [&](const std::string& topic) {
    return std::any_of(patterns.begin(), patterns.end(),
                       [&](const std::string& p) { return cli::TopicMatches(p, topic); });
  };
  HouseConfig house = DefaultHouse();
  std::set<std::string> seen;
  for (auto hp : {HeatPumpActuation::kSupplySetpoint, HeatPumpActuation::kHeatingCurveOffset,
                  HeatPumpActuation::kSgReady, HeatPumpActuation::kEnableRelay}) {
    house.actuation.heat_pump = hp;
    Setpoints sp = PlainSetpoints(house);
    sp.actuation.curve_offset_k = -1.0;
    sp.actuation.curve_supply_k = KelvinFromCelsius(30.0);
    sp.actuation.sg_ready_state = 3;
    sp.actuation.heat_pump_enable = true;
    sp.actuation.thermostat_target_k.assign(house.rooms.size(), KelvinFromCelsius(21.0));
    for (auto v : {ValveActuation::kRelays, ValveActuation::kRoomThermostats}) {
      house.actuation.valves = v;
      sp.actuation.relay_on.assign(house.rooms.size(), true);
      for (const auto& [topic, payload] : Messages(house, sp)) {
        EXPECT_TRUE(listed(topic)) << topic;
        seen.insert(topic.substr(topic.find("/actuation/")));
      }
    }
  }
  // 7 heat-pump topics and two per room: the list names no topic nothing publishes.
  EXPECT_EQ(seen.size(), 7 + 2 * house.rooms.size());
  EXPECT_TRUE(cli::TopicMatches("heatmpc/+/rooms/+/valve", "heatmpc/h/rooms/0.1/valve"));
  EXPECT_FALSE(cli::TopicMatches("heatmpc/+/rooms/+/valve", "heatmpc/h/rooms/0.1/valve/x"));
  EXPECT_FALSE(cli::TopicMatches("heatmpc/+/setpoints", "heatmpc/h"));
}

class ActuationService : public ApiFixture {
 protected:
  cli::MqttReply Send(const std::string& leaf, const std::string& payload) {
    return cli::HandleCommand(service_.get(), topics_, limits_, "heatmpc/default/" + leaf, payload);
  }
  cli::MqttTopics topics_;
  cli::MqttCommandLimits limits_;
  const std::string kH = "/api/v1/houses/default";
};

TEST_F(ActuationService, SetpointsCarryTheActuationBlockOverRest) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.5)).status, 200);
  const json sp = Json(Call("GET", kH + "/setpoints"));
  ASSERT_TRUE(sp.contains("actuation")) << sp.dump();
  EXPECT_EQ(sp["actuation"]["heat_pump"]["profile"], "supply_setpoint");
  EXPECT_EQ(sp["actuation"]["heat_pump"]["on"], sp["heat_pump_on"]);
  EXPECT_EQ(sp["actuation"]["heat_pump"]["supply_temperature_c"], sp["supply_temperature_c"]);
  for (const auto& [room, open] : sp["valves_open"].items()) {
    EXPECT_EQ(sp["actuation"]["valves"]["rooms"][room]["on"], open) << room;
  }
}

TEST_F(ActuationService, ModeSetOverMqttIsRestsModeChange) {
  // Home Assistant's select sends the bare option.
  cli::MqttReply reply = Send("mode/set", "shadow");
  ASSERT_TRUE(reply.ok) << reply.payload;
  EXPECT_EQ(reply.topic, "heatmpc/default/result");
  EXPECT_EQ(json::parse(reply.payload)["mode"], "shadow");
  EXPECT_EQ(Json(Call("GET", kH + "/mode"))["mode"], "shadow");
  EXPECT_EQ(Json(Call("GET", kH + "/setpoints"))["advisory"], true);
  reply = Send("mode/set", R"({"mode":"active"})");  // REST's body
  ASSERT_TRUE(reply.ok) << reply.payload;
  EXPECT_EQ(Json(Call("GET", kH + "/mode"))["mode"], "active");
  EXPECT_EQ(Json(Call("GET", kH + "/setpoints"))["advisory"], false);
  // A bad mode: REST's error, the payload itself to blame; nothing changes.
  reply = Send("mode/set", "turbo");
  EXPECT_FALSE(reply.ok);
  EXPECT_EQ(reply.topic, "heatmpc/default/error");
  const json error = json::parse(reply.payload);
  const json rest = Json(Call("PUT", kH + "/mode", R"({"mode":"turbo"})"));
  EXPECT_EQ(error["error"]["code"], rest["error"]["code"]);
  EXPECT_EQ(error["http_status"], 422);
  EXPECT_TRUE(error["error"]["field"].is_null());
  EXPECT_EQ(Json(Call("GET", kH + "/mode"))["mode"], "active");
  EXPECT_TRUE(cli::IsCommandTopic(topics_, "heatmpc/default/mode/set"));
  EXPECT_FALSE(cli::IsCommandTopic(topics_, "heatmpc/default/mode"));
}

TEST_F(ActuationService, HomeAssistantStringStatesAreValuesOrNoValue) {
  const HouseConfig& house = DefaultHouse();
  const std::string r0 = house.rooms[0].id, r1 = house.rooms[1].id;
  // As a Home Assistant template renders states(...): strings, "unavailable" when a sensor
  // is offline.
  const json body = {{"time", FormatTime(kT0)},
                     {"room_temperatures_c", {{r0, "20.9"}, {r1, "unavailable"}}},
                     {"valves_open", {{r0, "on"}, {r1, "off"}}},
                     {"outdoor_temperature_c", "-3.5"},
                     {"heat_pump_electric_power_w", "unknown"}};
  cli::MqttReply reply = Send("measurements", body.dump());
  ASSERT_TRUE(reply.ok) << reply.payload;
  const json result = json::parse(reply.payload);
  EXPECT_EQ(result["accepted"], 1);
  // Keys in JSON order (a body's fields are read sorted).
  EXPECT_EQ(result["ignored"], json({"/heat_pump_electric_power_w", "/room_temperatures_c/" + r1}))
      << result.dump();
  auto history = Json(Call("GET", kH + "/history?series=room_temperature_c." + r0 +
                                      ",outdoor_temperature_c,room_temperature_c." + r1));
  EXPECT_DOUBLE_EQ(history["series"]["room_temperature_c." + r0][0][1].get<double>(), 20.9)
      << history.dump();
  EXPECT_DOUBLE_EQ(history["series"]["outdoor_temperature_c"][0][1].get<double>(), -3.5);
  EXPECT_TRUE(history["series"]["room_temperature_c." + r1].empty());
  // Still refused: a string that is not wholly a number, a state that is not on/off.
  for (const json& bad :
       {json({{"time", FormatTime(kT0 + 900)}, {"outdoor_temperature_c", "3 C"}}),
        json({{"time", FormatTime(kT0 + 900)}, {"valves_open", {{r0, "half"}}}})}) {
    reply = Send("measurements", bad.dump());
    EXPECT_FALSE(reply.ok) << bad.dump();
    EXPECT_EQ(json::parse(reply.payload)["error"]["code"], "wrong_type") << reply.payload;
  }
}

TEST(ActuationDiscovery, ModeSelectAndTheProfilesOutputs) {
  HouseConfig house = DefaultHouse();
  house.actuation.heat_pump = HeatPumpActuation::kSgReady;
  std::map<std::string, json> by_topic;
  for (const auto& m : cli::HomeAssistantDiscovery(house, cli::MqttTopics{}, "homeassistant", "1"))
    by_topic[m.topic] = m.payload;
  const json& select = by_topic.at("homeassistant/select/heatmpc_default/mode/config");
  EXPECT_EQ(select["command_topic"], "heatmpc/default/mode/set");
  EXPECT_EQ(select["options"], json({"shadow", "active"}));
  EXPECT_EQ(select["state_topic"], "heatmpc/default/setpoints");
  const json& state =
      by_topic.at("homeassistant/sensor/heatmpc_default/sg_ready_state_command/config");
  EXPECT_EQ(state["device_class"], "enum");
  EXPECT_EQ(
      by_topic.count("homeassistant/binary_sensor/heatmpc_default/sg_ready_relay_1_command/config"),
      1u);
  EXPECT_EQ(
      by_topic.count("homeassistant/sensor/heatmpc_default/supply_temperature_command/config"), 0u);
  // A room sensor reads None (Home Assistant: unknown) until a room temperature arrived,
  // not the filter's start value.
  const json& room = by_topic.at("homeassistant/sensor/heatmpc_default/0_1_temperature/config");
  EXPECT_NE(room["value_template"].get<std::string>().find(
                "if value_json.last_room_measurement else None"),
            std::string::npos);
}

TEST_F(ActuationService, StateSaysWhetherAnyRoomTemperatureArrived) {
  EXPECT_TRUE(Json(Call("GET", kH + "/state"))["last_room_measurement"].is_null());
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.5)).status, 200);
  EXPECT_EQ(Json(Call("GET", kH + "/state"))["last_room_measurement"], FormatTime(kT0));
}

}  // namespace
}  // namespace heatmpc::testing
