// The heat pump's switching history as the flex MPC sees it (FlexSwitchingHistoryFor):
// whole steps, switches inside the first step (a replan within the hour), and that the
// rounding never lets a plan break the true minimum on- and off-times.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/control/flex_mpc.h"
#include "core/control/internal/flex_problem.h"
#include "core/reference/flex_reference.h"
#include "tests/core/control/flex_test_support.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

using testing::DefaultHouse;
using testing::FlatDay;
using testing::WithHorizon;

constexpr double kHourS = 3600.0;
constexpr int kOnSteps = 1, kOffSteps = 3;  // the default house: 1 h on, 3 h off

std::vector<bool> Bools(std::initializer_list<int> v) {
  std::vector<bool> out;
  for (int x : v) out.push_back(x != 0);
  return out;
}

TEST(FlexSwitchingHistory, WholeStepsInTheStateGiveTheTrailingRun) {
  const FlexSwitchingHistory h = FlexSwitchingHistoryFor(kOnSteps, kOffSteps, kHourS, true, 7200);
  EXPECT_EQ(h.on_history, Bools({0, 1, 1}));
  EXPECT_TRUE(h.decided.empty());
  const FlexSwitchingHistory off =
      FlexSwitchingHistoryFor(kOnSteps, kOffSteps, kHourS, false, 2 * kHourS + 900);
  EXPECT_EQ(off.on_history, Bools({1, 0, 0})) << "2 h 15 min counts as 2 whole hours";
}

TEST(FlexSwitchingHistory, NeverSwitchedBindsNothing) {
  const double never = std::numeric_limits<double>::infinity();
  for (bool on : {false, true}) {
    const FlexSwitchingHistory h = FlexSwitchingHistoryFor(kOnSteps, kOffSteps, kHourS, on, never);
    EXPECT_TRUE(h.decided.empty());
    const FlexSwitchingRules rules(kOnSteps, kOffSteps, h.on_history);
    EXPECT_TRUE(rules.IsFeasible({0})) << on;
    EXPECT_TRUE(rules.IsFeasible({1})) << on;
  }
}

// The sequence that aborted the server: on since 01:30, a replan at 01:45 for the hour
// starting 01:00, so the switch lies 1800 s after the horizon's start.
TEST(FlexSwitchingHistory, SwitchInsideTheFirstStepDecidesTheLeadingSteps) {
  const FlexSwitchingHistory on = FlexSwitchingHistoryFor(kOnSteps, kOffSteps, kHourS, true, -1800);
  EXPECT_EQ(on.decided, Bools({1, 1})) << "on until 02:30 at least: 01:00 and 02:00 stay on";
  EXPECT_EQ(on.on_history, Bools({0, 0, 0}));
  const FlexSwitchingHistory off =
      FlexSwitchingHistoryFor(kOnSteps, kOffSteps, kHourS, false, -1800);
  EXPECT_EQ(off.decided, Bools({0, 0, 0, 0})) << "off until 04:30 at least";
}

TEST(FlexSwitchingHistory, SwitchJustBeforeTheHorizonDecidesTheMinimumRun) {
  // Switched at 01:30 by a guard; the hourly plan at 02:00 sees 1800 s in the state.
  const FlexSwitchingHistory on = FlexSwitchingHistoryFor(kOnSteps, kOffSteps, kHourS, true, 1800);
  EXPECT_EQ(on.decided, Bools({1}));
  const FlexSwitchingHistory off =
      FlexSwitchingHistoryFor(kOnSteps, kOffSteps, kHourS, false, 1800);
  EXPECT_EQ(off.decided, Bools({0, 0, 0}));
}

// Every schedule the history admits keeps the true continuous-time rules: after switching
// on at t_sw the heat pump stays on until t_sw + 1 h, after switching off it stays off
// until t_sw + 3 h. And the rounding gives away at most one step: the schedule that
// switches at the first step boundary allowed by the rounded rules is admitted.
TEST(FlexSwitchingHistory, AdmittedSchedulesKeepTheTrueMinimumTimes) {
  const HouseConfig house = WithHorizon(DefaultHouse(), 6);
  for (bool on : {false, true}) {
    for (double since_s = -3600 + 900; since_s <= 5 * kHourS; since_s += 900) {
      const FlexSwitchingHistory h =
          FlexSwitchingHistoryFor(kOnSteps, kOffSteps, kHourS, on, since_s);
      const double switch_at_s = -since_s;  // relative to the horizon's start
      const double hold_until_s = switch_at_s + (on ? 1.0 : 3.0) * kHourS;
      int admitted = 0;
      int64_t earliest_change_s = INT64_MAX;
      for (unsigned pattern = 0; pattern < 64; ++pattern) {
        std::vector<int8_t> schedule(6);
        for (int j = 0; j < 6; ++j) schedule[j] = (pattern >> j) & 1u;
        if (!FlexScheduleRespectsRules(house, h.on_history, schedule, h.decided)) continue;
        ++admitted;
        for (int j = 0; j < 6; ++j) {
          if ((schedule[j] == 1) != on) {
            EXPECT_GE(j * kHourS, hold_until_s)
                << (on ? "on" : "off") << " since " << since_s << " s: step " << j;
            earliest_change_s = std::min<int64_t>(earliest_change_s, j * 3600);
            break;
          }
        }
      }
      EXPECT_GT(admitted, 0);
      EXPECT_LT(earliest_change_s - std::max(0.0, hold_until_s), kHourS + 1e-9)
          << (on ? "on" : "off") << " since " << since_s << " s: more than a step lost";
    }
  }
}

TEST(FlexMpc, KeepsDecidedLeadingStepsAndMatchesEnumeration) {
  const HouseConfig house = WithHorizon(DefaultHouse(), 8);
  // Warm house, expensive first hours: free, the plan would stay off; decided on, it
  // must stay on for the first two steps and still be optimal among such schedules.
  FlexMpcInput in = FlatDay(8, 5.0, 2.0, 22.0);
  for (int j = 3; j < 8; ++j) in.price_dkk_per_kwh[j] = 0.1;
  const FlexSwitchingHistory h = FlexSwitchingHistoryFor(kOnSteps, kOffSteps, kHourS, true, -1800);
  in.heat_pump_on_history = h.on_history;
  in.heat_pump_on_decided = h.decided;
  StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
  ASSERT_TRUE(mpc.ok());
  StatusOr<FlexMpcResult> r = mpc->Solve(in, {.time_budget_ms = 600000.0});
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_TRUE(r->proven_optimal());
  EXPECT_TRUE(r->hours[0].heat_pump_on);
  EXPECT_TRUE(r->hours[1].heat_pump_on);
  StatusOr<FlexReferenceResult> reference = SolveFlexByEnumeration(house, in);
  ASSERT_TRUE(reference.ok()) << reference.status().message();
  EXPECT_EQ(reference->schedule[0], 1);
  EXPECT_EQ(reference->schedule[1], 1);
  EXPECT_NEAR(r->objective_dkk, reference->objective_dkk,
              1e-4 * std::max(1.0, std::abs(reference->objective_dkk)));
}

TEST(FlexMpc, DecidedStepsThatBreakTheRulesAreAnErrorNotACrash) {
  const HouseConfig house = WithHorizon(DefaultHouse(), 6);
  FlexMpcInput in = FlatDay(6, 0.0, 1.0);
  in.heat_pump_on_history = Bools({1, 0});  // just switched off: 3 h off
  in.heat_pump_on_decided = Bools({1});
  StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
  ASSERT_TRUE(mpc.ok());
  StatusOr<FlexMpcResult> r = mpc->Solve(in);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("heat_pump_on_decided"), std::string::npos);
}

}  // namespace
}  // namespace heatmpc
