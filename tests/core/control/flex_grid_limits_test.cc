// The flex MPC with the grid operator's limits (FlexMpcInput::heat_pump_locked and
// electric_power_max_w, docs/flex-mpc.md "Grid limits"): locked steps are off, the minimum
// off-time counts the lock as off time, caps bound P_e, the plan pre-heats before a lock,
// and without limits nothing changes.
#include <gtest/gtest.h>

#include <limits>

#include "core/control/flex_mpc.h"
#include "core/control/internal/flex_problem.h"
#include "core/model/heat_pump_model.h"
#include "core/reference/flex_reference.h"
#include "tests/core/control/flex_test_support.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

using testing::DefaultHouse;
using testing::FlatDay;
using testing::HeatKwh;
using testing::MustSolve;
using testing::RandomInstance;
using testing::ScheduleOf;
using testing::WithHorizon;

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(FlexGridLimits, NoLimitsAndLimitsThatNeverBindGiveTheSamePlanBitForBit) {
  const HouseConfig house = WithHorizon(DefaultHouse(), 24);
  for (unsigned seed : {1u, 2u, 3u}) {
    const FlexMpcInput plain = RandomInstance(24, seed);
    FlexMpcInput limited = plain;
    limited.heat_pump_locked.assign(24, false);
    limited.electric_power_max_w.assign(24, kInf);
    const FlexMpcResult a = MustSolve(house, plain), b = MustSolve(house, limited);
    EXPECT_EQ(a.objective_dkk, b.objective_dkk) << "seed " << seed;
    EXPECT_EQ(a.nodes, b.nodes);
    for (int j = 0; j < 24; ++j) {
      EXPECT_EQ(a.hours[j].heat_pump_on, b.hours[j].heat_pump_on);
      EXPECT_EQ(a.hours[j].heat_power_w, b.hours[j].heat_power_w);
    }
  }
}

TEST(FlexGridLimits, LockedStepsAreOffAndTheMinimumOffTimeRunsFromTheStop) {
  const int h = 12;
  const HouseConfig house = WithHorizon(DefaultHouse(), h);
  // A cold day at a flat price: without a lock the heat pump runs every hour.
  FlexMpcInput in = FlatDay(h, -10.0, 1.0, 20.0);
  const FlexMpcResult free = MustSolve(house, in);
  for (int j = 0; j < h; ++j) ASSERT_TRUE(free.hours[j].heat_pump_on) << "hour " << j;
  in.heat_pump_locked.assign(h, false);
  in.heat_pump_locked[4] = in.heat_pump_locked[5] = true;  // a 2 h lock
  const FlexMpcResult locked = MustSolve(house, in);
  EXPECT_TRUE(locked.proven_optimal());
  const std::vector<int8_t> s = ScheduleOf(locked);
  EXPECT_EQ(s[4], 0);
  EXPECT_EQ(s[5], 0);
  // Off from 4: the minimum off-time (3 h) ends at 7, after the lock.
  EXPECT_EQ(s[6], 0) << "no restart before the minimum off-time since the stop";
  EXPECT_TRUE(FlexScheduleRespectsRules(house, in.heat_pump_on_history, s));
  EXPECT_EQ(s[7], 1) << "and at once after it, on a cold day";
  EXPECT_EQ(locked.hours[4].heat_power_w, 0.0);
  EXPECT_EQ(locked.hours[4].electric_power_w, 0.0);
}

// A lock is a stretch without heat: the tracking term makes the plan store heat in the slab
// before it. On a cold day with cheap hours before a 3 h lock the hours before it get more
// heat than without the lock.
TEST(FlexGridLimits, PreHeatsBeforeALockInTheCold) {
  const int h = 16;
  const HouseConfig house = WithHorizon(DefaultHouse(), h);
  FlexMpcInput in = FlatDay(h, -8.0, 1.0, 21.0);
  in.state_k = {KelvinFromCelsius(21.9), KelvinFromCelsius(21.0)};  // about steady
  const FlexMpcResult without = MustSolve(house, in);
  in.heat_pump_locked.assign(h, false);
  for (int j = 6; j < 9; ++j) in.heat_pump_locked[j] = true;
  const FlexMpcResult with = MustSolve(house, in);
  EXPECT_TRUE(with.proven_optimal());
  const double before_without = HeatKwh(without, 3, 6), before_with = HeatKwh(with, 3, 6);
  EXPECT_GT(before_with, before_without + 0.5)
      << "heat in the 3 h before the lock: " << before_with << " kWh with it, " << before_without
      << " kWh without";
  EXPECT_EQ(HeatKwh(with, 6, 9), 0.0);
  // The room at the end of the lock is warmer than it would be with the free plan's heat
  // before it and nothing during it.
  EXPECT_GT(with.hours[8].mean_room_temperature_k, KelvinFromCelsius(20.0));
}

TEST(FlexGridLimits, CapsBoundTheElectricPowerEveryHour) {
  const int h = 12;
  const HouseConfig house = WithHorizon(DefaultHouse(), h);
  FlexMpcInput in = FlatDay(h, -10.0, 1.0, 20.0);
  const FlexMpcResult free = MustSolve(house, in);
  double peak_w = 0.0;
  for (const FlexHourPlan& p : free.hours) peak_w = std::max(peak_w, p.electric_power_w);
  ASSERT_GT(peak_w, 900.0);
  in.electric_power_max_w.assign(h, 800.0);
  in.electric_power_max_w[2] = 150.0;                                 // below P_e,min (250 W): off
  in.electric_power_max_w[3] = house.heat_pump.electric_power_min_w;  // exactly the minimum
  const FlexMpcResult capped = MustSolve(house, in);
  EXPECT_TRUE(capped.proven_optimal()) << SolveOutcomeName(capped.outcome);
  bool binds = false;
  for (int j = 0; j < h; ++j) {
    EXPECT_LE(capped.hours[j].electric_power_w, in.electric_power_max_w[j] + 1e-9) << "hour " << j;
    binds = binds || capped.hours[j].electric_power_w > 799.0;
  }
  EXPECT_TRUE(binds) << "the cap binds in some hour";
  EXPECT_FALSE(capped.hours[2].heat_pump_on);
  if (capped.hours[3].heat_pump_on) {
    EXPECT_NEAR(capped.hours[3].electric_power_w, house.heat_pump.electric_power_min_w, 1e-6);
  }
  EXPECT_GT(capped.objective_dkk, free.objective_dkk);
}

TEST(FlexGridLimits, ImpossibleCombinationsAreRefusedNamingTheField) {
  const HouseConfig house = WithHorizon(DefaultHouse(), 6);
  StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
  ASSERT_TRUE(mpc.ok());
  FlexMpcInput in = FlatDay(6, 0.0, 1.0);
  in.heat_pump_on_decided = {true};
  in.heat_pump_locked = {true, false, false, false, false, false};
  StatusOr<FlexMpcResult> r = mpc->Solve(in);
  ASSERT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("heat_pump_on_decided"), std::string::npos);
  EXPECT_NE(r.status().message().find("heat_pump_locked"), std::string::npos);
  in.heat_pump_locked.clear();
  in.electric_power_max_w = {100.0, kInf, kInf, kInf, kInf, kInf};
  r = mpc->Solve(in);
  ASSERT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("electric_power_max_w"), std::string::npos);
  in.heat_pump_on_decided.clear();
  in.electric_power_max_w = {-1.0, kInf, kInf, kInf, kInf, kInf};
  EXPECT_NE(mpc->Solve(in).status().message().find("electric_power_max_w"), std::string::npos);
  in.electric_power_max_w.clear();
  in.heat_pump_locked = {true};
  EXPECT_NE(mpc->Solve(in).status().message().find("heat_pump_locked"), std::string::npos);
}

// A lock cuts the run in progress short (the grid operator decides), and the minimum
// off-time then runs from the lock.
TEST(FlexGridLimits, ALockEndsTheRunInProgressAndTheOffTimeStartsThere) {
  FlexSwitchingHistory h{{false, true}, {}};  // on for one step, minimum on-time 2 steps
  CutSwitchingHistoryAtLock(2, {false, false, true}, &h);
  EXPECT_EQ(h.on_history, (std::vector<bool>{false, true})) << "the lock comes after the run";
  CutSwitchingHistoryAtLock(2, {true, false, false}, &h);
  EXPECT_EQ(h.on_history, (std::vector<bool>{false, true, true}));
  EXPECT_TRUE(h.decided.empty());
  FlexSwitchingHistory decided{{false, false, false}, {true, true, true}};  // switched on now
  CutSwitchingHistoryAtLock(3, {false, true, false}, &decided);
  EXPECT_EQ(decided.decided, (std::vector<bool>{true}));
  EXPECT_EQ(decided.on_history, (std::vector<bool>{false, true, true, true}));
  FlexSwitchingHistory off{{true, false}, {false, false}};  // off: nothing to cut
  CutSwitchingHistoryAtLock(2, {true, true, false}, &off);
  EXPECT_EQ(off.on_history, (std::vector<bool>{true, false}));
  EXPECT_EQ(off.decided, (std::vector<bool>{false, false}));

  // In a solve: a heat pump with a 2 h minimum on-time that started an hour ago meets a lock.
  HouseConfig house = WithHorizon(DefaultHouse(), 8);
  house.heat_pump.min_on_time_s = 7200.0;
  StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
  ASSERT_TRUE(mpc.ok());
  FlexMpcInput in = FlatDay(8, -5.0, 1.0, 20.0);
  in.heat_pump_on_history = {false, true};
  in.heat_pump_locked.assign(8, false);
  in.heat_pump_locked[0] = true;
  StatusOr<FlexMpcResult> refused = mpc->Solve(in);
  ASSERT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("heat_pump_locked"), std::string::npos);
  FlexSwitchingHistory cut{in.heat_pump_on_history, {}};
  CutSwitchingHistoryAtLock(2, FlexForcedOffSteps(house.heat_pump, in.heat_pump_locked, {}, 8),
                            &cut);
  in.heat_pump_on_history = cut.on_history;
  in.heat_pump_on_decided = cut.decided;
  const FlexMpcResult r = MustSolve(house, in);
  const std::vector<int8_t> s = ScheduleOf(r);
  EXPECT_EQ(s[0], 0);
  EXPECT_EQ(s[1], 0);
  EXPECT_EQ(s[2], 0) << "3 h off from the lock";
  EXPECT_EQ(s[3], 1);
}

}  // namespace
}  // namespace heatmpc
