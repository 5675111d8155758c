#include "service/wire_schedule.h"

#include <gtest/gtest.h>

#include "core/common/units.h"
#include "tests/support/test_house.h"

namespace heatmpc::service {
namespace {

using nlohmann::json;

// What GET .../schedule gives back is what PUT .../schedule reads, and the stored form.
TEST(WireSchedule, ScheduleAndAwayRoundTripThroughTheirJson) {
  const HouseConfig& house = testing::DefaultHouse();
  ReferenceSchedule schedule;
  ASSERT_TRUE(ParseSchedule(json::parse(R"({"rooms": {"1.4": [
      {"days": ["sun", "mon"], "time": "23:59", "reference_c": 19.5},
      {"days": ["wed"], "time": "00:00", "reference_c": 15}]}})"),
                            house, &schedule)
                  .ok());
  ASSERT_EQ(schedule.rooms.size(), house.rooms.size());
  const std::vector<ScheduleSwitch>& points = schedule.rooms[house.RoomIndex("1.4")];
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].weekdays, 1 | (1 << 6));
  EXPECT_EQ(points[0].minute_of_day, 23 * 60 + 59);
  EXPECT_DOUBLE_EQ(points[0].reference_k, KelvinFromCelsius(19.5));
  const json out = ScheduleJson(schedule, house);
  EXPECT_EQ(out["rooms"]["1.4"][0]["days"], json({"mon", "sun"}));  // week order
  EXPECT_EQ(out["rooms"]["1.4"][1]["time"], "00:00");
  EXPECT_EQ(out["rooms"].size(), 1u);
  ReferenceSchedule again;
  ASSERT_TRUE(ParseSchedule(out, house, &again).ok());
  EXPECT_EQ(ScheduleJson(again, house), out);

  AwayOverride away;
  ASSERT_TRUE(ParseAway(json::parse(R"({"until": "2021-01-08T16:00:00+01:00",
                                        "reference_c": 16.5, "rooms": ["0.3"]})"),
                        house, &away)
                  .ok());
  EXPECT_EQ(away.rooms, std::vector<int>{house.RoomIndex("0.3")});
  const json a = AwayJson(away, house);
  EXPECT_EQ(a["until"], "2021-01-08T15:00:00Z");
  AwayOverride back;
  ASSERT_TRUE(ParseAway(a, house, &back).ok());
  EXPECT_EQ(back.until_s, away.until_s);
  EXPECT_EQ(AwayJson(back, house), a);
}

TEST(WireSchedule, RefusesTheFirstProblemNamingItsPointer) {
  const HouseConfig& house = testing::DefaultHouse();
  ReferenceSchedule schedule;
  Status s = ParseSchedule(json::parse(R"({"rooms": {"0.1": [
      {"days": ["mon"], "time": "06:00", "reference_c": 21},
      {"days": ["tue"], "time": "07:00", "reference_c": 21, "note": "x"}]}})"),
                           house, &schedule);
  EXPECT_EQ(s.field(), "/rooms/0.1/1/note");
  EXPECT_EQ(s.reason(), "unknown_field");
  EXPECT_TRUE(schedule.rooms.empty()) << "nothing is filled on an error";
  AwayOverride away;
  s = ParseAway(json::parse(R"({"until": "2021-01-08T16:00:00Z", "reference_c": 17,
                                "rooms": ["0.3", "0.3"]})"),
                house, &away);
  EXPECT_EQ(s.field(), "/rooms/1");
  EXPECT_EQ(s.reason(), "duplicate_room");
}

}  // namespace
}  // namespace heatmpc::service
