// Stale means stale: once no room measurement has arrived for operation.stale_after_s of
// wall-clock time, a read of the setpoints is told frost-safe heating, marked stale with a
// reason, even though no control step runs (the sensor feed died).
#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

const std::string kH = "/api/v1/houses/default";

using StaleAtReadTime = ApiFixture;

TEST_F(StaleAtReadTime, SetpointsGoStaleWhenDataStopAndRecoverWhenTheyReturn) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 19.0)).status, 200);
  nlohmann::json sp = Json(Call("GET", kH + "/setpoints"));
  EXPECT_FALSE(sp["stale"].get<bool>());
  EXPECT_EQ(sp["reason"], "fake engine");

  now_s_ += 3500;  // within stale_after_s (3600 s)
  EXPECT_FALSE(Json(Call("GET", kH + "/setpoints"))["stale"].get<bool>());

  now_s_ += 200;  // 3700 s without a room measurement
  sp = Json(Call("GET", kH + "/setpoints"));
  EXPECT_TRUE(sp["stale"].get<bool>()) << sp.dump();
  EXPECT_EQ(sp["source"], "fallback");
  EXPECT_NE(sp["reason"].get<std::string>().find(
                "no room measurement since 2021-01-04T00:00:00Z: frost-safe heating"),
            std::string::npos)
      << sp.dump();
  EXPECT_EQ(sp["time"], FormatTime(kT0 + 3600)) << "the slot the house's clock has reached";
  EXPECT_EQ(sp["computed_at"], FormatTime(kNowS + 3600)) << "when the data went stale";
  // The rooms were at 19 C, above the 16 C frost reference: no heating needed.
  EXPECT_FALSE(sp["heat_pump_on"].get<bool>());

  // Data return: the next sample steps and the setpoints are fresh again.
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0 + 3 * 3600, 19.0)).status, 200);
  sp = Json(Call("GET", kH + "/setpoints"));
  EXPECT_FALSE(sp["stale"].get<bool>()) << sp.dump();
}

TEST_F(StaleAtReadTime, TheHouseDecidesHowLongItsDataMayPause) {
  HouseConfig patient = DefaultHouse();
  patient.id = "patient";
  patient.operation.stale_after_s = 4 * 3600.0;
  ASSERT_EQ(Call("POST", "/api/v1/houses", HouseToJson(patient)).status, 201);
  ASSERT_EQ(Call("POST", "/api/v1/houses/patient/measurements", Sample(kT0, 19.0)).status, 200);
  now_s_ += 3 * 3600;
  EXPECT_FALSE(Json(Call("GET", "/api/v1/houses/patient/setpoints"))["stale"].get<bool>());
  now_s_ += 3600 + 60;
  EXPECT_TRUE(Json(Call("GET", "/api/v1/houses/patient/setpoints"))["stale"].get<bool>());
}

TEST_F(StaleAtReadTime, AHouseThatNeverSteppedIsInitialNotStale) {
  const nlohmann::json sp = Json(Call("GET", kH + "/setpoints"));
  EXPECT_EQ(sp["source"], "initial");
  EXPECT_FALSE(sp["stale"].get<bool>());
}

// Staleness by the data's time: a sample posted now with a time 2 h ago steps, but setpoints
// valid until 1 h 45 min ago are stale on a real server (not a replay).
class StaleByDataTime : public ApiFixture {
 protected:
  void SetUp() override {
    accept_past_data_ = false;
    ApiFixture::SetUp();
  }
};

TEST_F(StaleByDataTime, SetpointsForOldDataAreStaleWhateverArrivedWhen) {
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kNowS - 2 * 3600, 19.0)).status, 200);
  nlohmann::json sp = Json(Call("GET", kH + "/setpoints"));
  EXPECT_TRUE(sp["stale"].get<bool>()) << sp.dump();
  EXPECT_EQ(sp["source"], "fallback");
  EXPECT_NE(sp["reason"].get<std::string>().find("behind the server clock: frost-safe heating"),
            std::string::npos)
      << sp.dump();
  EXPECT_GE(ParseTime(sp["valid_until"].get<std::string>()).value(), kNowS)
      << "the frost-safe setpoint holds for now, not for the old slot";

  // A sample of now: fresh again.
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kNowS, 19.0)).status, 200);
  sp = Json(Call("GET", kH + "/setpoints"));
  EXPECT_FALSE(sp["stale"].get<bool>()) << sp.dump();
}

TEST_F(StaleAtReadTime, AReplayJudgesOnlyByWhenDataArrived) {
  // The fixture replays 2021 data at a 2023 server clock (accept_past_data): not stale.
  ASSERT_EQ(Call("POST", kH + "/measurements", Sample(kT0, 19.0)).status, 200);
  EXPECT_FALSE(Json(Call("GET", kH + "/setpoints"))["stale"].get<bool>());
}

}  // namespace
}  // namespace heatmpc::testing
