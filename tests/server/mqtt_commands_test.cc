// MQTT commands against REST: the same body gives the same outcome and the same error, and
// bad input stores nothing (server/automation/mqtt_commands.h).
#include "server/automation/mqtt_commands.h"

#include <gtest/gtest.h>

#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

using nlohmann::json;

class MqttCommands : public ApiFixture {
 protected:
  cli::MqttReply Send(const std::string& leaf, const std::string& payload) {
    return cli::HandleCommand(service_.get(), topics_, limits_, "heatmpc/default/" + leaf, payload);
  }
  size_t StoredSamples() {
    auto r = Call("GET", kH + "/history?series=room_temperature_c.0.1");
    return Json(r)["series"]["room_temperature_c.0.1"].size();
  }
  cli::MqttTopics topics_;
  cli::MqttCommandLimits limits_;
  const std::string kH = "/api/v1/houses/default";
};

TEST_F(MqttCommands, BadMeasurementsGiveRestsErrorAndStoreNothing) {
  const std::string bodies[] = {
      "{not json",
      R"({"time":"2021-01-04T06:15:00Z","room_temperatures_c":{"9.9":20}})",
      R"({"time":"2021-01-04T06:15:00Z","room_temperatures_c":{"0.1":"warm"}})",
      R"({"time":"2021-01-04T06:15:00Z","outdoor_temperature_c":99})",
      R"({"time":"2031-01-04T06:15:00Z"})",
      R"({"time":"2021-01-04T06:15:00Z","colour":"blue"})",
      R"({"samples":[{"time":"2021-01-04T06:15:00Z"},{"time":"yesterday"}]})",
      R"({"outdoor_temperature_c":NaN})"};
  for (const std::string& body : bodies) {
    api::Response rest = Call("POST", kH + "/measurements", body);
    cli::MqttReply mqtt = Send("measurements", body);
    EXPECT_FALSE(mqtt.ok) << body;
    EXPECT_EQ(mqtt.topic, "heatmpc/default/error");
    const json reply = json::parse(mqtt.payload);
    EXPECT_EQ(reply["error"], Json(rest)["error"]) << body;
    EXPECT_EQ(reply["http_status"], rest.status) << body;
    EXPECT_EQ(reply["topic"], "heatmpc/default/measurements");
    EXPECT_GE(rest.status, 400);
    EXPECT_LT(rest.status, 500);
  }
  EXPECT_EQ(StoredSamples(), 0u);
}

TEST_F(MqttCommands, AMeasurementRunsTheSlotsStepAsRestDoes) {
  cli::MqttReply reply = Send("measurements", Sample(kT0, 20.5));
  ASSERT_TRUE(reply.ok) << reply.payload;
  EXPECT_EQ(reply.topic, "heatmpc/default/result");
  EXPECT_EQ(json::parse(reply.payload)["control_steps_run"], 1);
  EXPECT_EQ(Json(Call("GET", kH + "/setpoints"))["time"], FormatTime(kT0));
  // The same sample again (QoS 1 may deliver twice) runs nothing and stores no second row.
  reply = Send("measurements", Sample(kT0, 20.5));
  EXPECT_EQ(json::parse(reply.payload)["control_steps_run"], 0);
  EXPECT_EQ(StoredSamples(), 1u);
}

TEST_F(MqttCommands, ReferencesAsRestBodyOrBareNumber) {
  cli::MqttReply reply = Send("references/set", R"({"rooms":{"0.1":22.5}})");
  ASSERT_TRUE(reply.ok) << reply.payload;
  EXPECT_EQ(json::parse(reply.payload)["rooms"]["0.1"], 22.5);
  reply = Send("rooms/0.2/reference/set", "19.5");
  ASSERT_TRUE(reply.ok) << reply.payload;
  EXPECT_EQ(Json(Call("GET", kH + "/references"))["rooms"]["0.2"], 19.5);

  // Outside the comfort range: REST's 422, blamed on the payload itself.
  reply = Send("rooms/0.2/reference/set", "40");
  EXPECT_FALSE(reply.ok);
  json error = json::parse(reply.payload);
  EXPECT_EQ(error["http_status"], 422);
  EXPECT_TRUE(error["error"]["field"].is_null());  // the payload itself
  api::Response rest = Call("PUT", kH + "/references", R"({"rooms":{"0.2":40}})");
  EXPECT_EQ(error["error"]["code"], Json(rest)["error"]["code"]);
  EXPECT_EQ(error["error"]["message"], Json(rest)["error"]["message"]);

  EXPECT_EQ(json::parse(Send("rooms/9.9/reference/set", "21").payload)["http_status"], 422);
  EXPECT_EQ(json::parse(Send("rooms/0.2/reference/set", "warm").payload)["http_status"], 400);
  EXPECT_EQ(json::parse(Send("rooms/0.2/reference/set", "\"21\"").payload)["http_status"], 422);
  rest = Call("PUT", kH + "/references", R"({"rooms":{"0.1":99}})");
  reply = Send("references/set", R"({"rooms":{"0.1":99}})");
  EXPECT_EQ(json::parse(reply.payload)["error"], Json(rest)["error"]);
  EXPECT_EQ(Json(Call("GET", kH + "/references"))["rooms"]["0.1"], 22.5);  // unchanged
}

TEST_F(MqttCommands, ForecastsAsRestBodies) {
  const std::string prices =
      R"({"points":[{"time":"2021-01-04T00:00:00Z","price_dkk_per_kwh":0.5},)"
      R"({"time":"2021-01-04T00:15:00Z","price_dkk_per_kwh":0.7}]})";
  cli::MqttReply reply = Send("forecasts/prices/set", prices);
  ASSERT_TRUE(reply.ok) << reply.payload;
  EXPECT_EQ(json::parse(reply.payload)["accepted"], 2);
  auto stored = Json(Call("GET", kH + "/forecasts/prices?from=2021-01-04T00:00:00Z"));
  ASSERT_EQ(stored["points"].size(), 2u);
  EXPECT_EQ(stored["points"][1]["time"], "2021-01-04T00:15:00Z");  // a quarter hour kept
  const std::string bad = R"({"points":[{"time":"2021-01-04T00:00:00Z","price_dkk_per_kwh":900}]})";
  reply = Send("forecasts/prices/set", bad);
  EXPECT_EQ(json::parse(reply.payload)["error"],
            Json(Call("PUT", kH + "/forecasts/prices", bad))["error"]);
}

TEST_F(MqttCommands, GridLimitsAsRestBodies) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
  auto lock = [](int64_t from_s, int64_t to_s) {
    return json{{"from", FormatTime(from_s)}, {"to", FormatTime(to_s)}, {"lock", true}};
  };
  // Bad bodies: REST's error (field named), nothing stored. The checks of the REST test
  // (tests/api/grid_limits_test.cc) are the parser's; these show MQTT reaches the same one.
  json many = json::array();
  for (int k = 0; k < 4; ++k) many.push_back(lock(kT0 + k * 7200, kT0 + k * 7200 + 1800));
  const std::string bad[] = {
      "{not json", "[]", json{{"intervals", {lock(kT0 + 7200, kT0 + 3600)}}}.dump(),
      json{{"intervals", {{{"from", FormatTime(kT0)}, {"to", FormatTime(kT0 + 3600)}}}}}.dump(),
      json{{"intervals", many}}.dump()};
  for (const std::string& body : bad) {
    const api::Response rest = Call("PUT", kH + "/grid-limits", body);
    const cli::MqttReply mqtt = Send("grid_limits/set", body);
    EXPECT_FALSE(mqtt.ok) << body;
    EXPECT_EQ(mqtt.topic, "heatmpc/default/error");
    const json reply = json::parse(mqtt.payload);
    EXPECT_EQ(reply["error"], Json(rest)["error"]) << body;
    EXPECT_EQ(reply["http_status"], rest.status) << body;
    EXPECT_EQ(reply["topic"], "heatmpc/default/grid_limits/set");
  }
  EXPECT_EQ(json::parse(Send("grid_limits/set", bad[2]).payload)["error"]["field"],
            "/intervals/0/to");
  EXPECT_TRUE(Json(Call("GET", kH + "/grid-limits"))["pushed"].empty());

  // A good body: stored as a PUT stores it, answered with REST's body.
  const std::string good = json{{"intervals", {lock(kT0 + 3600, kT0 + 7200)}}}.dump();
  cli::MqttReply reply = Send("grid_limits/set", good);
  ASSERT_TRUE(reply.ok) << reply.payload;
  EXPECT_EQ(reply.topic, "heatmpc/default/result");
  json answer = json::parse(reply.payload);
  EXPECT_EQ(answer["topic"], "heatmpc/default/grid_limits/set");
  answer.erase("topic");
  EXPECT_EQ(answer, Json(Call("GET", kH + "/grid-limits")));
  EXPECT_EQ(answer["pushed"][0]["from"], FormatTime(kT0 + 3600));
  // A bad push after it leaves it in force; an empty list clears it.
  EXPECT_FALSE(Send("grid_limits/set", bad[4]).ok);
  EXPECT_EQ(Json(Call("GET", kH + "/grid-limits"))["pushed"].size(), 1u);
  ASSERT_TRUE(Send("grid_limits/set", R"({"intervals":[]})").ok);
  EXPECT_TRUE(Json(Call("GET", kH + "/grid-limits"))["pushed"].empty());
}

TEST_F(MqttCommands, UnknownHouseAndOversizedPayload) {
  cli::MqttReply reply =
      cli::HandleCommand(service_.get(), topics_, limits_, "heatmpc/nohouse/measurements", "{}");
  EXPECT_EQ(reply.topic, "heatmpc/nohouse/error");
  EXPECT_EQ(json::parse(reply.payload)["http_status"], 404);
  limits_.max_payload_bytes = 10;
  reply = Send("measurements", Sample(kT0, 20.5));
  EXPECT_EQ(json::parse(reply.payload)["http_status"], 413);
  EXPECT_EQ(StoredSamples(), 0u);
}

TEST_F(MqttCommands, ATopicThatIsNotUtf8GetsAJsonErrorReply) {
  cli::MqttReply reply =
      cli::HandleCommand(service_.get(), topics_, limits_, "heatmpc/\xff\xfe/measurements", "{}");
  EXPECT_FALSE(reply.ok);
  ASSERT_TRUE(json::accept(reply.payload)) << reply.payload;
  EXPECT_EQ(json::parse(reply.payload)["http_status"], 404);
}

TEST_F(MqttCommands, OnlyTheCommandTopicsAreCommands) {
  EXPECT_TRUE(cli::IsCommandTopic(topics_, "heatmpc/h/measurements"));
  EXPECT_TRUE(cli::IsCommandTopic(topics_, "heatmpc/h/references/set"));
  EXPECT_TRUE(cli::IsCommandTopic(topics_, "heatmpc/h/rooms/0.1/reference/set"));
  EXPECT_TRUE(cli::IsCommandTopic(topics_, "heatmpc/h/forecasts/prices/set"));
  EXPECT_TRUE(cli::IsCommandTopic(topics_, "heatmpc/h/grid_limits/set"));
  EXPECT_FALSE(cli::IsCommandTopic(topics_, "heatmpc/h/grid_limits"));
  EXPECT_FALSE(cli::IsCommandTopic(topics_, "heatmpc/h/forecasts/tides/set"));
  EXPECT_FALSE(cli::IsCommandTopic(topics_, "heatmpc/h/setpoints"));
  EXPECT_FALSE(cli::IsCommandTopic(topics_, "heatmpc/h/references"));
  EXPECT_FALSE(cli::IsCommandTopic(topics_, "other/h/measurements"));
  EXPECT_TRUE(
      cli::HandleCommand(service_.get(), topics_, limits_, "heatmpc/h/state", "{}").topic.empty());
}

}  // namespace
}  // namespace heatmpc::testing
