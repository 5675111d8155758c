// The barrier at the control step: an exception from one house's step must not end the
// process; that house gets the fail-safe setpoint with a reason, the exception is logged
// and counted, and every other house is served as before.
#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

const std::string kH = "/api/v1/houses/default";
const std::string kOther = "/api/v1/houses/other";

class StepBarrier : public ApiFixture {
 protected:
  void SetUp() override {
    ApiFixture::SetUp();
    HouseConfig other = DefaultHouse();
    other.id = "other";
    other.name = "The neighbours";
    ASSERT_EQ(Call("POST", "/api/v1/houses", HouseToJson(other)).status, 201);
  }
  void TearDown() override {
    FakeControlEngine::throw_for_house.clear();
    FakeControlEngine::fail_safe_throws = false;
    ApiFixture::TearDown();
  }
};

TEST_F(StepBarrier, AThrowingStepGivesTheFailSafeSetpointAndOtherHousesCarryOn) {
  FakeControlEngine::throw_for_house = "default";
  api::Response r = Call("POST", kH + "/measurements", Sample(kT0, 19.0));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(r)["control_steps_run"], 1) << "the slot was stepped, fail-safe";
  const nlohmann::json sp = Json(Call("GET", kH + "/setpoints"));
  EXPECT_EQ(sp["source"], "fallback");
  EXPECT_NE(sp["reason"].get<std::string>().find("internal error: vector<bool>::_M_fill_insert"),
            std::string::npos)
      << sp.dump();
  EXPECT_EQ(sp["time"], FormatTime(kT0));
  ASSERT_EQ(logged_errors_.size(), 1u);
  EXPECT_NE(logged_errors_[0].find("house 'default'"), std::string::npos) << logged_errors_[0];
  const std::string metrics = Call("GET", "/metrics").body;
  EXPECT_NE(metrics.find("heatmpc_control_step_exceptions_total{house=\"default\"} 1"),
            std::string::npos);

  // The other house is untouched and steps normally.
  r = Call("POST", kOther + "/measurements", Sample(kT0, 19.0));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(Call("GET", kOther + "/setpoints"))["reason"], "fake engine");
  // The failing house recovers as soon as its step stops throwing.
  FakeControlEngine::throw_for_house.clear();
  r = Call("POST", kH + "/measurements", Sample(kT0 + 900, 19.0));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(Call("GET", kH + "/setpoints"))["reason"], "fake engine");
}

TEST_F(StepBarrier, WhenTheFailSafeThrowsTooTheRequestFailsAndNothingElseDoes) {
  FakeControlEngine::throw_for_house = "default";
  FakeControlEngine::fail_safe_throws = true;
  api::Response r = Call("POST", kH + "/measurements", Sample(kT0, 19.0));
  EXPECT_EQ(r.status, 500);
  EXPECT_EQ(Json(r)["error"]["code"], "control_step_failed");
  EXPECT_NE(Json(r)["error"]["message"].get<std::string>().find("fail-safe step failed too"),
            std::string::npos);
  // A sample that opens a slot commits with its step: neither was stored.
  EXPECT_EQ(Json(Call("GET", kH + "/setpoints"))["source"], "initial");
  const std::string room = "room_temperature_c." + DefaultHouse().rooms[0].id;
  EXPECT_TRUE(Json(Call("GET", kH + "/history?series=" + room))["series"][room].empty());
  // Once the engine works again the same sample is accepted and steps.
  FakeControlEngine::throw_for_house.clear();
  r = Call("POST", kH + "/measurements", Sample(kT0, 19.0));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(r)["control_steps_run"], 1);
  EXPECT_EQ(Call("POST", kOther + "/measurements", Sample(kT0, 19.0)).status, 200);
  EXPECT_EQ(Call("GET", "/api/v1/health").status, 200);
}

}  // namespace
}  // namespace heatmpc::testing
