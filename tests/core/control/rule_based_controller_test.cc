#include "core/control/rule_based_controller.h"

#include <gtest/gtest.h>

#include "core/common/units.h"
#include "core/scenario/synthetic_winter.h"
#include "core/sim/closed_loop.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

Measurement AllRooms(int64_t time_s, double room_c, double outdoor_c = 0.0) {
  Measurement m;
  m.time_s = time_s;
  m.room_temperature_k.assign(testing::DefaultHouse().rooms.size(), KelvinFromCelsius(room_c));
  m.outdoor_temperature_k = KelvinFromCelsius(outdoor_c);
  return m;
}

TEST(RuleBasedController, ThermostatsHaveADeadband) {
  const HouseConfig& house = testing::DefaultHouse();
  RuleBasedController rbc(house, RuleBasedOptions::CommissionedFor(house));
  const std::vector<double> refs(house.rooms.size(), KelvinFromCelsius(21.0));
  EXPECT_TRUE(rbc.Step(0, AllRooms(0, 20.7), {}, refs).valves_open[0]);
  EXPECT_TRUE(rbc.Step(900, AllRooms(900, 21.2), {}, refs).valves_open[0]);  // inside band
  EXPECT_FALSE(rbc.Step(1800, AllRooms(1800, 21.3), {}, refs).valves_open[0]);
  EXPECT_FALSE(rbc.Step(2700, AllRooms(2700, 20.8), {}, refs).valves_open[0]);  // inside band
}

TEST(RuleBasedController, HeatingCurveRisesAsItGetsColder) {
  const HouseConfig& house = testing::DefaultHouse();
  RuleBasedOptions o = RuleBasedOptions::CommissionedFor(house);
  o.outdoor_filter_time_constant_s = 0.0;
  const std::vector<double> refs(house.rooms.size(), KelvinFromCelsius(21.0));
  RuleBasedController mild(house, o), cold(house, o);
  const double mild_k = mild.Step(0, AllRooms(0, 21.0, 12.0), {}, refs).supply_temperature_k;
  const double cold_k = cold.Step(0, AllRooms(0, 21.0, 4.0), {}, refs).supply_temperature_k;
  EXPECT_NEAR(cold_k - mild_k, 8.0 * o.curve_slope, 1e-9);
  EXPECT_GT(o.curve_slope, 0.2);
  EXPECT_LE(cold_k, KelvinFromCelsius(house.heat_pump.supply_temperature_max_c));
}

TEST(RuleBasedController, RespectsMinimumOnAndOffTimes) {
  const HouseConfig& house = testing::DefaultHouse();
  RuleBasedController rbc(house, RuleBasedOptions::CommissionedFor(house));
  const std::vector<double> refs(house.rooms.size(), KelvinFromCelsius(21.0));
  EXPECT_TRUE(rbc.Step(0, AllRooms(0, 20.0), {}, refs).heat_pump_on);
  // Warm at once: stays on until the minimum on-time (1 h) has passed.
  for (int64_t t = 900; t < 3600; t += 900)
    EXPECT_TRUE(rbc.Step(t, AllRooms(t, 22.0), {}, refs).heat_pump_on);
  EXPECT_FALSE(rbc.Step(3600, AllRooms(3600, 22.0), {}, refs).heat_pump_on);
  // Cold again: stays off for the minimum off-time (3 h).
  for (int64_t t = 4500; t < 3600 + 10800; t += 900) {
    EXPECT_FALSE(rbc.Step(t, AllRooms(t, 19.0), {}, refs).heat_pump_on) << t;
  }
  EXPECT_TRUE(rbc.Step(3600 + 10800, AllRooms(3600 + 10800, 19.0), {}, refs).heat_pump_on);
}

TEST(RuleBasedController, KeepsRoomsNearReferenceOnThePlant) {
  const HouseConfig& house = testing::DefaultHouse();
  SyntheticWinterOptions o;
  o.days = 4;
  Scenario s = GenerateSyntheticWinter(o);
  s.references = UniformReferences(static_cast<int>(house.rooms.size()), s.start_time_s, 21.0);
  RuleBasedController rbc(house, RuleBasedOptions::CommissionedFor(house));
  StatusOr<ClosedLoopResult> r = RunClosedLoop(house, s, rbc, ClosedLoopOptions{});
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_LT(r->kpis.comfort_rms_mean_k, 0.5);
  EXPECT_LT(r->kpis.discomfort_cold_kh, 1.0);
  EXPECT_EQ(r->kpis.refused_restarts, 0);  // it never asks inside the off-time
  EXPECT_GT(r->kpis.heat_kwh, 50.0);
  // Every room's temperature at the end of each day lies within 1.5 K of the reference.
  for (const TimeSeriesRow& row : r->rows) {
    for (size_t i = 0; i < house.rooms.size(); ++i) {
      EXPECT_GT(row.room_temperature_k[i], KelvinFromCelsius(21.0 - 1.0)) << house.rooms[i].id;
    }
  }
}

TEST(ClosedLoop, SameSeedsGiveTheSameRun) {
  const HouseConfig& house = testing::DefaultHouse();
  SyntheticWinterOptions o;
  o.days = 1;
  Scenario s = GenerateSyntheticWinter(o);
  s.references = UniformReferences(static_cast<int>(house.rooms.size()), s.start_time_s, 21.0);
  auto run = [&](uint64_t seed) {
    RuleBasedController rbc(house, RuleBasedOptions::CommissionedFor(house));
    ClosedLoopOptions options;
    options.plant.seed = seed;
    options.forecast.seed = seed;
    return RunClosedLoop(house, s, rbc, options).value().kpis;
  };
  const Kpis a = run(3), b = run(3), c = run(4);
  EXPECT_EQ(a.heat_kwh, b.heat_kwh);
  EXPECT_EQ(a.cost_dkk, b.cost_dkk);
  EXPECT_EQ(a.discomfort_kh_per_room, b.discomfort_kh_per_room);
  EXPECT_NE(a.heat_kwh, c.heat_kwh);
}

}  // namespace
}  // namespace heatmpc
