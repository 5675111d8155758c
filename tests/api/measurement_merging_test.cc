// Home automation posts one sensor per change: samples at one time merge field by field,
// a step sees the newest value of every field (and says which were too old), sensors
// without a value are left out without losing the rest, late samples are flagged, and a
// house whose clock was pushed ahead by a wrong sample can be rewound.
#include "core/common/units.h"
#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

const std::string kH = "/api/v1/houses/default";
using nlohmann::json;

std::string At(int64_t t) { return "\"time\":\"" + FormatTime(t) + "\""; }

class MeasurementMerging : public ApiFixture {
 protected:
  std::vector<double> History(const std::string& series) {
    const json h = Json(Call("GET", kH + "/history?series=" + series));
    std::vector<double> v;
    for (const auto& p : h["series"][series]) v.push_back(p[1].get<double>());
    return v;
  }
};

TEST_F(MeasurementMerging, ASecondPostAtTheSameTimeAddsFieldsInsteadOfReplacingTheSample) {
  const int64_t t = kT0 + 5 * 900 + 60;
  ASSERT_EQ(Call("POST", kH + "/measurements",
                 "{" + At(t) + ",\"room_temperatures_c\":{\"0.1\":20.4,\"0.2\":20.1}}")
                .status,
            200);
  ASSERT_EQ(
      Call("POST", kH + "/measurements", "{" + At(t) + ",\"outdoor_temperature_c\":1.5}").status,
      200);
  ASSERT_EQ(
      Call("POST", kH + "/measurements", "{" + At(t) + ",\"room_temperatures_c\":{\"0.2\":20.3}}")
          .status,
      200);
  EXPECT_EQ(History("room_temperature_c.0.1"), std::vector<double>{20.4});
  EXPECT_EQ(History("room_temperature_c.0.2"), std::vector<double>{20.3}) << "the newer value";
  EXPECT_EQ(History("outdoor_temperature_c"), std::vector<double>{1.5});
}

TEST_F(MeasurementMerging, AStepSeesTheNewestValueOfEveryFieldAndNamesTheOldOnes) {
  // Rooms at 05:50, PV at 05:20 (too old by 06:00), outdoor at 06:00 (opens the slot).
  ASSERT_EQ(
      Call("POST", kH + "/measurements", "{" + At(kT0 + 5 * 3600 + 1200) + ",\"pv_power_w\":300}")
          .status,
      200);
  json rooms;
  for (const RoomConfig& r : DefaultHouse().rooms) rooms[r.id] = 20.5;
  rooms.erase("1.4");
  ASSERT_EQ(
      Call("POST", kH + "/measurements",
           json{{"time", FormatTime(kT0 + 5 * 3600 + 3000)}, {"room_temperatures_c", rooms}}.dump())
          .status,
      200);
  FakeControlEngine::steps = 0;
  api::Response r = Call("POST", kH + "/measurements",
                         "{" + At(kT0 + 6 * 3600) + ",\"outdoor_temperature_c\":-2}");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(r)["control_steps_run"], 1);
  const Measurement& m = FakeControlEngine::last_inputs.measurement;
  ASSERT_TRUE(m.outdoor_temperature_k.has_value());
  EXPECT_NEAR(*m.outdoor_temperature_k, 271.15, 1e-9);
  ASSERT_TRUE(m.room_temperature_k[0].has_value()) << "the rooms posted ten minutes earlier";
  EXPECT_NEAR(*m.room_temperature_k[0], 293.65, 1e-9);
  EXPECT_FALSE(m.room_temperature_k[DefaultHouse().RoomIndex("1.4")].has_value());
  EXPECT_FALSE(m.pv_power_w.has_value()) << "40 minutes old: left out";
  const json notes = Json(Call("GET", kH + "/setpoints"))["notes"];
  const std::string text = notes.dump();
  EXPECT_NE(text.find("room 1.4 (no value yet)"), std::string::npos) << text;
  EXPECT_NE(text.find("PV power (last 2021-01-04T05:20:00Z)"), std::string::npos) << text;
}

// A backfill (home automation back after an outage posts the slots it missed in one
// request): each slot steps with its own sample, as if posted one by one, not stale
// because a later sample of the same request is newer than the step.
TEST_F(MeasurementMerging, ABatchOfSeveralSlotsStepsEachWithItsOwnSample) {
  json samples = json::array();
  for (int k = 0; k < 3; ++k) {
    json rooms;
    for (const RoomConfig& r : DefaultHouse().rooms) rooms[r.id] = 20.0 + 0.1 * k;
    samples.push_back({{"time", FormatTime(kT0 + k * 900 + 60)},
                       {"room_temperatures_c", rooms},
                       {"outdoor_temperature_c", -1.0 - k}});
  }
  // on_step runs before a step records its inputs: it sees the previous step's.
  std::vector<Measurement> seen;
  FakeControlEngine::on_step = [&seen] {
    seen.push_back(FakeControlEngine::last_inputs.measurement);
  };
  FakeControlEngine::steps = 0;
  const api::Response r = Call("POST", kH + "/measurements", json{{"samples", samples}}.dump());
  FakeControlEngine::on_step = nullptr;
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(r)["control_steps_run"], 3);
  ASSERT_EQ(seen.size(), 3u);
  seen.erase(seen.begin());
  seen.push_back(FakeControlEngine::last_inputs.measurement);
  for (int k = 0; k < 3; ++k) {
    const Measurement& m = seen[k];
    ASSERT_TRUE(m.outdoor_temperature_k.has_value()) << "step " << k;
    EXPECT_NEAR(*m.outdoor_temperature_k, KelvinFromCelsius(-1.0 - k), 1e-9) << "step " << k;
    ASSERT_TRUE(m.room_temperature_k[0].has_value()) << "step " << k << " saw no room";
    EXPECT_NEAR(*m.room_temperature_k[0], KelvinFromCelsius(20.0 + 0.1 * k), 1e-9);
  }
}

TEST_F(MeasurementMerging, SensorsWithoutAValueAreLeftOutAndTheRestIsStored) {
  api::Response r = Call("POST", kH + "/measurements",
                         "{" + At(kT0) +
                             ",\"outdoor_temperature_c\":\"unavailable\",\"pv_power_w\":null,"
                             "\"room_temperatures_c\":{\"0.1\":20.5,\"0.2\":\"unknown\"},"
                             "\"valves_open\":{\"0.1\":null}}");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(r)["ignored"], (json{"/outdoor_temperature_c", "/pv_power_w",
                                      "/room_temperatures_c/0.2", "/valves_open/0.1"}));
  EXPECT_EQ(History("room_temperature_c.0.1"), std::vector<double>{20.5});
  EXPECT_TRUE(History("outdoor_temperature_c").empty());
  // Anything else in a string is still wrong.
  r = Call("POST", kH + "/measurements", "{" + At(kT0) + ",\"outdoor_temperature_c\":\"warm\"}");
  EXPECT_EQ(r.status, 422);
  EXPECT_EQ(Json(r)["error"]["field"], "/outdoor_temperature_c");
}

TEST_F(MeasurementMerging, ALateSampleIsStoredAndSaysItCannotStep) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 3600, 20.0)).status, 200);
  const api::Response r = Call("POST", kH + "/measurements", Sample(kT0 + 900, 20.0));
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(Json(r)["control_steps_run"], 0);
  ASSERT_EQ(Json(r)["warnings"].size(), 1u) << r.body;
  EXPECT_NE(Json(r)["warnings"][0].get<std::string>().find("cannot step"), std::string::npos);
  // Within the slot of the last step: normal, no warning.
  const api::Response same = Call("POST", kH + "/measurements", Sample(kT0 + 3600 + 300, 20.0));
  EXPECT_FALSE(Json(same).contains("warnings")) << same.body;
}

// One sample stamped a day ahead froze the house: every later sample at the right time was
// "late". Rewinding the clock deletes what came after the right time and lets it step.
TEST_F(MeasurementMerging, RewindingTheClockUnfreezesAHouse) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 20.0)).status, 200);
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 86400, 20.0)).status, 200);  // wrong
  api::Response late = Call("POST", kH + "/measurements", Sample(kT0 + 900, 20.0));
  ASSERT_EQ(Json(late)["control_steps_run"], 0);
  EXPECT_EQ(Call("POST", kH + "/control/step", "{" + At(kT0 + 1800) + "}").status, 409);
  const api::Response rewound =
      Call("POST", kH + "/clock/rewind", "{\"to\":\"" + FormatTime(kT0 + 3600) + "\"}");
  ASSERT_EQ(rewound.status, 200) << rewound.body;
  EXPECT_EQ(Json(rewound)["time"], FormatTime(kT0)) << "back to the last good step";
  const api::Response ok = Call("POST", kH + "/measurements", Sample(kT0 + 1800, 20.0));
  EXPECT_EQ(Json(ok)["control_steps_run"], 1) << ok.body;
  EXPECT_TRUE(History("room_temperature_c.0.1").size() == 3u) << "00:00, 00:15, 00:30";
  EXPECT_EQ(service_->store()->steps().CountEvents("default", "clock_rewound", 0, INT64_MAX).value(), 1);
  // Without "to" it says what it needs.
  const api::Response bad =
      Call("POST", kH + "/clock/rewind", "{\"time\":\"2021-01-04T00:00:00Z\"}");
  EXPECT_EQ(bad.status, 422);
  EXPECT_EQ(Json(bad)["error"]["field"], "/to");
}

TEST_F(MeasurementMerging, SamplesInAWindowCanBeDeleted) {
  for (int k = 0; k < 4; ++k) {
    ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + k * 900, 20.0 + k)).status, 200);
  }
  api::Response r = Call("DELETE", kH + "/measurements?from=" + FormatTime(kT0 + 900) +
                                       "&to=" + FormatTime(kT0 + 2700));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(r)["deleted"], 2);
  EXPECT_EQ(History("room_temperature_c.0.1"), (std::vector<double>{20.0, 23.0}));
  EXPECT_EQ(service_->store()->steps().CountEvents("default", "samples_deleted", 0, INT64_MAX).value(), 1);
  EXPECT_EQ(Call("DELETE", kH + "/measurements?from=" + FormatTime(kT0)).status, 422);
  EXPECT_EQ(
      Call("DELETE", kH + "/measurements?from=" + FormatTime(kT0) + "&to=" + FormatTime(kT0 + 900),
           "", false)
          .status,
      401);
}

}  // namespace
}  // namespace heatmpc::testing
