// Clock trouble (docs/service.md, "Clock trouble"): the rows of that table not covered
// elsewhere. Exact duplicates are idempotent, samples out of order within a slot are
// stored in time order without a second step, and times with UTC offsets are instants (a
// daylight-saving switch of the client's local time is invisible).
#include "tests/api/api_fixture.h"

namespace heatmpc::testing {
namespace {

const std::string kH = "/api/v1/houses/default";
using nlohmann::json;

class ClockTrouble : public ApiFixture {
 protected:
  json History(const std::string& series) {
    return Json(Call("GET", kH + "/history?series=" + series))["series"][series];
  }
  static std::string Room() { return "room_temperature_c." + DefaultHouse().rooms[0].id; }
};

TEST_F(ClockTrouble, AnExactDuplicateIsIdempotent) {
  const std::string body = Sample(kT0 + 60, 20.5);
  const api::Response first = Call("POST", kH + "/measurements", body);
  ASSERT_EQ(first.status, 200);
  EXPECT_EQ(Json(first)["control_steps_run"], 1);
  const json setpoints = Json(Call("GET", kH + "/setpoints"));
  const api::Response second = Call("POST", kH + "/measurements", body);
  ASSERT_EQ(second.status, 200) << second.body;
  EXPECT_EQ(Json(second)["control_steps_run"], 0) << "the slot has stepped";
  EXPECT_FALSE(Json(second).contains("warnings")) << second.body;
  const json h = History(Room());
  ASSERT_EQ(h.size(), 1u) << h.dump();
  EXPECT_DOUBLE_EQ(h[0][1].get<double>(), 20.5);
  EXPECT_EQ(Json(Call("GET", kH + "/setpoints")), setpoints) << "issued setpoints never change";
}

TEST_F(ClockTrouble, SamplesOutOfOrderWithinASlotAreStoredInTimeOrderAndStepOnce) {
  ASSERT_EQ(Json(Call("POST", kH + "/measurements", Sample(kT0 + 600, 21.0)))["control_steps_run"],
            1);
  const api::Response earlier = Call("POST", kH + "/measurements", Sample(kT0 + 300, 20.0));
  ASSERT_EQ(earlier.status, 200);
  EXPECT_EQ(Json(earlier)["control_steps_run"], 0);
  EXPECT_FALSE(Json(earlier).contains("warnings")) << "same slot as the last step: normal";
  const json h = History(Room());
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[0][0], FormatTime(kT0 + 300));
  EXPECT_EQ(h[1][0], FormatTime(kT0 + 600));
  // The house's newest sample is the newest in time, not the last posted.
  EXPECT_EQ(Json(Call("GET", kH))["status"]["last_measurement"], FormatTime(kT0 + 600));
}

TEST_F(ClockTrouble, OffsetsAreInstantsSoADaylightSavingSwitchIsInvisible) {
  // 2021-03-28: Central European clocks go from 02:00 +01:00 to 03:00 +02:00. The two
  // local stamps below are 15 minutes apart in UTC: consecutive slots, two steps.
  const int64_t before_s = 1616892300;  // 2021-03-28T00:45:00Z
  auto post = [&](const std::string& time, double c) {
    json rooms;
    for (const RoomConfig& room : DefaultHouse().rooms) rooms[room.id] = c;
    return Call("POST", kH + "/measurements",
                json{{"time", time}, {"room_temperatures_c", rooms}}.dump());
  };
  api::Response r = post("2021-03-28T01:45:00+01:00", 20.0);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(r)["control_steps_run"], 1);
  r = post("2021-03-28T03:00:00+02:00", 20.5);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Json(r)["control_steps_run"], 1) << "the next slot, not an hour later or earlier";
  // The same instant written with another offset is the same sample: it merges.
  r = post("2021-03-28T00:45:00Z", 19.5);
  ASSERT_EQ(r.status, 200);
  const json h = History(Room());
  ASSERT_EQ(h.size(), 2u) << h.dump();
  EXPECT_EQ(h[0][0], FormatTime(before_s));
  EXPECT_DOUBLE_EQ(h[0][1].get<double>(), 19.5);
  EXPECT_EQ(h[1][0], FormatTime(before_s + 900));
}

}  // namespace
}  // namespace heatmpc::testing
