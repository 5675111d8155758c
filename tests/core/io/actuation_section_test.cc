// The house file's "actuation" section: each profile reads, validates with JSON pointers,
// and round-trips; an absent section is today's behaviour and is not written.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/io/house_file.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

using nlohmann::json;

json DefaultJson() { return json::parse(HouseToJson(testing::DefaultHouse())); }

std::string Describe(const HouseFileResult& r) {
  std::string s;
  for (const FieldProblem& p : r.problems) s += p.path + ": " + p.message + "\n";
  return s;
}

bool HasProblem(const HouseFileResult& r, const std::string& path) {
  for (const FieldProblem& p : r.problems) {
    if (p.path == path) return true;
  }
  return false;
}

HouseFileResult WithActuation(const json& section) {
  json j = DefaultJson();
  j["actuation"] = section;
  return ParseHouseJson(j.dump());
}

const json kCurve = json::array({json::array({-12, 35}), json::array({15, 24})});

TEST(ActuationSection, AbsentIsTodaysBehaviourAndIsNotWritten) {
  HouseFileResult r = ParseHouseJson(DefaultJson().dump());
  ASSERT_TRUE(r.ok()) << Describe(r);
  EXPECT_EQ(r.house.actuation.valves, ValveActuation::kRelays);
  EXPECT_EQ(r.house.actuation.heat_pump, HeatPumpActuation::kSupplySetpoint);
  EXPECT_FALSE(json::parse(HouseToJson(r.house)).contains("actuation"));
}

TEST(ActuationSection, ReadsEveryProfileAndRoundTrips) {
  const std::vector<json> pumps = {
      {{"profile", "supply_setpoint"}},
      {{"profile", "heating_curve_offset"},
       {"curve", kCurve},
       {"offset_min_k", -5},
       {"offset_max_k", 8},
       {"offset_step_k", 0.5}},
      {{"profile", "sg_ready"},
       {"curve", kCurve},
       {"state3_boost_k", 2},
       {"state4_boost_k", 5},
       {"lock_allowed", false},
       {"state4_allowed", true}},
      {{"profile", "enable_relay"}, {"curve", kCurve}},
  };
  for (const json& pump : pumps) {
    SCOPED_TRACE(pump.dump());
    const json section = {
        {"valves",
         {{"profile", "room_thermostats"},
          {"shift_k", 4},
          {"deadband_k", 1},
          {"target_min_c", 7},
          {"target_max_c", 28}}},
        {"heat_pump", pump},
        {"following", {{"not_following_after_s", 7200}, {"supply_tolerance_k", 2}}}};
    HouseFileResult r = WithActuation(section);
    ASSERT_TRUE(r.ok()) << Describe(r);
    const ActuationConfig& a = r.house.actuation;
    EXPECT_EQ(a.valves, ValveActuation::kRoomThermostats);
    EXPECT_DOUBLE_EQ(a.room_thermostats.shift_k, 4.0);
    EXPECT_DOUBLE_EQ(a.room_thermostats.target_min_c, 7.0);
    EXPECT_DOUBLE_EQ(a.following.not_following_after_s, 7200.0);
    EXPECT_EQ(HeatPumpActuationName(a.heat_pump), pump["profile"].get<std::string>());
    // Write then read gives the same configuration (and the same text).
    HouseFileResult again = ParseHouseJson(HouseToJson(r.house));
    ASSERT_TRUE(again.ok()) << Describe(again);
    EXPECT_EQ(HouseToJson(again.house), HouseToJson(r.house));
    EXPECT_EQ(json::parse(HouseToJson(r.house))["actuation"]["heat_pump"], pump);
  }
  HouseFileResult offset = WithActuation({{"heat_pump", pumps[1]}});
  ASSERT_TRUE(offset.ok()) << Describe(offset);
  ASSERT_EQ(offset.house.actuation.heating_curve.size(), 2u);
  EXPECT_DOUBLE_EQ(offset.house.actuation.heating_curve[1].outdoor_c, 15.0);
  EXPECT_DOUBLE_EQ(offset.house.actuation.heating_curve[1].supply_c, 24.0);
  EXPECT_DOUBLE_EQ(offset.house.actuation.curve_offset.offset_step_k, 0.5);
  EXPECT_EQ(offset.house.actuation.valves, ValveActuation::kRelays);
}

TEST(ActuationSection, CurveRulesNameThePoint) {
  // bk2020's pump supplies 20-35 C.
  HouseFileResult r =
      WithActuation({{"heat_pump",
                      {{"profile", "enable_relay"},
                       {"curve", json::array({json::array({-12, 35}), json::array({-15, 40}),
                                              json::array({15, "x"})})}}}});
  EXPECT_TRUE(HasProblem(r, "/actuation/heat_pump/curve/2/1")) << Describe(r);  // not a number
  r = WithActuation({{"heat_pump",
                      {{"profile", "enable_relay"},
                       {"curve", json::array({json::array({-12, 35}), json::array({-15, 40})})}}}});
  EXPECT_TRUE(HasProblem(r, "/actuation/heat_pump/curve/1/0")) << Describe(r);  // unsorted
  EXPECT_TRUE(HasProblem(r, "/actuation/heat_pump/curve/1/1")) << Describe(r);  // above 35 C
  r = WithActuation(
      {{"heat_pump", {{"profile", "sg_ready"}, {"curve", json::array({json::array({0, 30})})}}}});
  EXPECT_TRUE(HasProblem(r, "/actuation/heat_pump/curve")) << Describe(r);  // one point
  r = WithActuation({{"heat_pump", {{"profile", "sg_ready"}}}});
  EXPECT_TRUE(HasProblem(r, "/actuation/heat_pump/curve")) << Describe(r);  // required
}

TEST(ActuationSection, ProfileRulesNameTheField) {
  HouseFileResult r = WithActuation({{"heat_pump",
                                      {{"profile", "heating_curve_offset"},
                                       {"curve", kCurve},
                                       {"offset_step_k", 0},
                                       {"offset_min_k", 2}}}});
  EXPECT_TRUE(HasProblem(r, "/actuation/heat_pump/offset_step_k")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/actuation/heat_pump/offset_min_k")) << Describe(r);  // no 0
  // bk2020's band is 0.5 K cold, 1.5 K warm: shift must exceed the wider side + 0.5 / 2.
  r = WithActuation({{"valves", {{"profile", "room_thermostats"}, {"shift_k", 1.7}}}});
  EXPECT_TRUE(HasProblem(r, "/actuation/valves/shift_k")) << Describe(r);
  r = WithActuation({{"valves", {{"profile", "room_thermostats"}, {"shift_k", 1.8}}}});
  EXPECT_TRUE(r.ok()) << Describe(r);
  r = WithActuation(
      {{"valves", {{"profile", "room_thermostats"}, {"target_min_c", 25}, {"target_max_c", 20}}}});
  EXPECT_TRUE(HasProblem(r, "/actuation/valves/target_min_c")) << Describe(r);
  r = WithActuation({{"heat_pump",
                      {{"profile", "sg_ready"},
                       {"curve", kCurve},
                       {"state3_boost_k", 5},
                       {"state4_boost_k", 4}}}});
  EXPECT_TRUE(HasProblem(r, "/actuation/heat_pump/state4_boost_k")) << Describe(r);
  // Another profile's field, an unknown profile, an unknown part.
  r = WithActuation({{"valves", {{"profile", "relays"}, {"shift_k", 3}}},
                     {"heat_pump", {{"profile", "modbus"}}},
                     {"grid", {}}});
  EXPECT_TRUE(HasProblem(r, "/actuation/valves/shift_k")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/actuation/heat_pump/profile")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/actuation/grid")) << Describe(r);
  r = WithActuation({{"following", {{"supply_tolerance_k", -1}}}});
  EXPECT_TRUE(HasProblem(r, "/actuation/following/supply_tolerance_k")) << Describe(r);
  r = WithActuation(json::array());
  EXPECT_TRUE(HasProblem(r, "/actuation")) << Describe(r);
}

}  // namespace
}  // namespace heatmpc
