// The per-room upper layer (core/control/room_plan_mpc.h): what it plans for the rooms a
// mean would hide, that it honours the heat pump's rules and the grid operator's limits, and
// that the branch and bound's optimum is the best of every on/off schedule solved apart by
// Ipopt.
#include "core/control/room_plan_mpc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/common/units.h"
#include "core/control/internal/flex_problem.h"
#include "core/reference/room_plan_reference.h"
#include "tests/core/control/flex_test_support.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

using testing::DefaultHouse;
using testing::FlatDay;
using testing::WithHorizon;

constexpr double kReferenceC = 21.0;

// A day at a constant ambient temperature with every room and floor at the given offsets
// from the reference.
RoomPlanInput Day(const HouseConfig& house, double ambient_c, double price_dkk_per_kwh,
                  double room_offset_k = 0.0, double floor_offset_k = 1.0) {
  const int n = static_cast<int>(house.rooms.size());
  const int h = house.flex_mpc.horizon_steps;
  RoomPlanInput in;
  in.flex = FlatDay(h, ambient_c, price_dkk_per_kwh, kReferenceC);
  in.multizone_state_k = Eigen::VectorXd(2 * n);
  in.multizone_state_k.head(n).setConstant(KelvinFromCelsius(kReferenceC + floor_offset_k));
  in.multizone_state_k.tail(n).setConstant(KelvinFromCelsius(kReferenceC + room_offset_k));
  in.room_reference_k = Eigen::MatrixXd::Constant(n, h, KelvinFromCelsius(kReferenceC));
  return in;
}

RoomPlanResult MustSolve(const HouseConfig& house, const RoomPlanInput& in) {
  StatusOr<RoomPlanMpc> mpc = RoomPlanMpc::Create(house);
  EXPECT_TRUE(mpc.ok()) << mpc.status().message();
  StatusOr<RoomPlanResult> r = mpc->Solve(in, {.time_budget_ms = 600000.0});
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.ok() ? *r : RoomPlanResult{};
}

int RoomIndex(const HouseConfig& house, const std::string& id) {
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    if (house.rooms[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

TEST(RoomPlanMpc, KeepsEveryRoomAtItsReferenceOnAColdDay) {
  const HouseConfig house = WithHorizon(DefaultHouse(), 24);
  const RoomPlanResult r = MustSolve(house, Day(house, -5.0, 1.0));
  ASSERT_EQ(r.plan.hours.size(), 24u);
  EXPECT_TRUE(r.plan.proven_optimal());
  EXPECT_LE(r.plan.objective_dkk - r.plan.lower_bound_dkk,
            house.flex_mpc.optimality_gap_dkk + 1e-9);
  // Every room from the fifth hour (the floors need that long to reach the air) to the
  // last four (where heat bought lasts past the horizon, and the plan lets a room drift a
  // little, as any finite horizon does): at its reference within 0.02 K, since heat costs
  // less than a room below it; and none below the cold bound at any hour.
  EXPECT_NEAR(r.cold_k_h, 0.0, 1e-9);
  for (int i = 0; i < r.room_temperature_k.rows(); ++i) {
    for (int j = 4; j < r.room_temperature_k.cols() - 4; ++j) {
      EXPECT_GE(r.room_temperature_k(i, j), KelvinFromCelsius(kReferenceC) - 0.02)
          << "room " << house.rooms[i].id << " hour " << j;
    }
  }
  // The room that loses most for its floor (0.7) gets more heat per square metre than the
  // house on average.
  const int leaky = RoomIndex(house, "0.7");
  ASSERT_GE(leaky, 0);
  double total_w = r.room_heat_w.sum(), area_m2 = house.TotalFloorAreaM2();
  EXPECT_GT(r.room_heat_w.row(leaky).sum() / house.rooms[leaky].floor_area_m2,
            1.2 * total_w / area_m2);
  // The plan's heat per hour is the rooms' sum, and the electricity the true curve needs.
  for (int j = 0; j < 24; ++j) {
    EXPECT_NEAR(r.plan.hours[j].heat_power_w, r.room_heat_w.col(j).sum(), 1e-6);
    if (r.plan.hours[j].heat_pump_on) {
      EXPECT_GE(r.plan.hours[j].electric_power_w, house.heat_pump.electric_power_min_w - 1e-6);
    } else {
      EXPECT_EQ(r.plan.hours[j].heat_power_w, 0.0);
    }
  }
}

TEST(RoomPlanMpc, BuysHeatInCheapHoursAndCoastsThroughDearOnes) {
  const HouseConfig house = WithHorizon(DefaultHouse(), 24);
  RoomPlanInput in = Day(house, 0.0, 1.0);
  for (int j = 8; j < 14; ++j) in.flex.price_dkk_per_kwh[j] = 6.0;
  const RoomPlanResult r = MustSolve(house, in);
  double dear_kwh = 0.0, before_kwh = 0.0;
  for (int j = 8; j < 14; ++j) dear_kwh += r.plan.hours[j].heat_power_w / 1000.0;
  for (int j = 2; j < 8; ++j) before_kwh += r.plan.hours[j].heat_power_w / 1000.0;
  EXPECT_LT(dear_kwh, 0.5 * before_kwh);
  EXPECT_NEAR(r.cold_k_h, 0.0, 1e-9);
}

TEST(RoomPlanMpc, HonoursLocksCapsAndTheSwitchingRules) {
  const HouseConfig house = WithHorizon(DefaultHouse(), 24);
  RoomPlanInput in = Day(house, -8.0, 1.0);
  in.flex.heat_pump_locked.assign(24, false);
  in.flex.electric_power_max_w.assign(24, std::numeric_limits<double>::infinity());
  for (int j = 4; j < 6; ++j) in.flex.heat_pump_locked[j] = true;
  for (int j = 10; j < 16; ++j) in.flex.electric_power_max_w[j] = 600.0;
  const RoomPlanResult r = MustSolve(house, in);
  std::vector<int8_t> schedule;
  for (int j = 0; j < 24; ++j) {
    schedule.push_back(r.plan.hours[j].heat_pump_on ? 1 : 0);
    if (j >= 4 && j < 6) {
      EXPECT_FALSE(r.plan.hours[j].heat_pump_on) << j;
    }
    if (j >= 10 && j < 16) {
      EXPECT_LE(r.plan.hours[j].electric_power_w, 600.0 + 1e-6) << j;
    }
  }
  const HeatPumpConfig& hp = house.heat_pump;
  const double step_s = house.flex_mpc.sample_time_s;
  FlexSwitchingRules rules(SwitchingRuleSteps(hp.min_on_time_s, step_s),
                           SwitchingRuleSteps(hp.min_off_time_s, step_s), {});
  EXPECT_TRUE(rules.IsFeasible(schedule));
}

// The switching rows cut off exactly the schedules the rules forbid. The reference below
// enumerates only what the rules allow and solves the plan's own LP for each, so a row that
// wrongly forbids an allowed schedule would pass it unseen: here, with the pump on or off
// before the horizon and switched 1-3 hours ago (the minimum off-time is 3 h, the on-time
// 1 h), each of the 2^6 on/off schedules must be feasible in the plan's LP if and only if
// the flex MPC's automaton allows it.
TEST(RoomPlanMpc, ItsSwitchingRowsAllowExactlyTheSchedulesTheRulesAllow) {
  const int h = 6;
  const HouseConfig house = WithHorizon(DefaultHouse(), h);
  StatusOr<RoomPlanMpc> mpc = RoomPlanMpc::Create(house);
  ASSERT_TRUE(mpc.ok());
  const std::vector<std::vector<bool>> histories = {{},
                                                    {true},
                                                    {false},
                                                    {true, false},
                                                    {false, true},
                                                    {true, true},
                                                    {false, false},
                                                    {true, false, false},
                                                    {true, true, true, true}};
  for (const std::vector<bool>& history : histories) {
    RoomPlanInput in = Day(house, -2.0, 1.0);
    in.flex.heat_pump_on_history = history;
    StatusOr<RoomPlanMpc::Built> built = mpc->Build(in);
    ASSERT_TRUE(built.ok()) << built.status().message();
    std::string name;
    for (bool on : history) name += on ? '1' : '0';
    int allowed = 0;
    for (int mask = 0; mask < (1 << h); ++mask) {
      std::vector<int8_t> schedule(h);
      MilpProblem lp = built->milp;
      bool within_bounds = true;
      for (int j = 0; j < h; ++j) {
        schedule[j] = static_cast<int8_t>((mask >> j) & 1);
        const int c = built->on_column[j];
        // The history's own constraints on the leading steps are fixed bounds.
        if (schedule[j] < lp.column_lower()[c] || schedule[j] > lp.column_upper()[c]) {
          within_bounds = false;
        }
        lp.SetColumnBounds(c, schedule[j], schedule[j]);
      }
      StatusOr<MilpResult> r = SolveMilp(lp);
      ASSERT_TRUE(r.ok()) << r.status().message();
      const bool feasible = within_bounds && r->has_solution();
      EXPECT_EQ(feasible, built->schedule_allowed(schedule))
          << "history '" << name << "', schedule mask " << mask;
      allowed += feasible ? 1 : 0;
    }
    EXPECT_GT(allowed, 1) << name;
  }
}

TEST(RoomPlanMpc, NamesTheFieldOfABadInput) {
  const HouseConfig house = WithHorizon(DefaultHouse(), 6);
  StatusOr<RoomPlanMpc> mpc = RoomPlanMpc::Create(house);
  ASSERT_TRUE(mpc.ok());
  RoomPlanInput in = Day(house, 0.0, 1.0);
  in.multizone_state_k = Eigen::VectorXd::Zero(3);
  StatusOr<RoomPlanResult> r = mpc->Solve(in);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.status().message().find("multizone_state_k"), std::string::npos);
  in = Day(house, 0.0, 1.0);
  in.room_reference_k(2, 3) = std::nan("");
  r = mpc->Solve(in);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("room_reference_k"), std::string::npos);
}

// Every on/off schedule of a 6-hour horizon that the switching rules allow, each solved
// apart by Ipopt (core/reference/room_plan_reference.h): the branch and bound's plan is the
// best of them.
TEST(RoomPlanReference, MatchesIpoptEnumerationOverEveryOnOffSchedule) {
  const int h = 6;
  const HouseConfig house = WithHorizon(DefaultHouse(), h);
  StatusOr<RoomPlanMpc> mpc = RoomPlanMpc::Create(house);
  ASSERT_TRUE(mpc.ok());
  for (int instance = 0; instance < 3; ++instance) {
    RoomPlanInput in = Day(house, instance == 0 ? -5.0 : 2.0, 1.0, instance == 2 ? -0.8 : 0.2, 0.5);
    // The pump on before the horizon (instance 1) and stopped an hour ago (instance 2).
    if (instance == 1) in.flex.heat_pump_on_history = {true, true};
    if (instance == 2) in.flex.heat_pump_on_history = {true, false};
    for (int j = 0; j < h; ++j) in.flex.price_dkk_per_kwh[j] = 0.5 + ((j * 7 + instance * 3) % 5);
    StatusOr<RoomPlanResult> planned = mpc->Solve(in, {.time_budget_ms = 600000.0});
    ASSERT_TRUE(planned.ok()) << planned.status().message();
    ASSERT_TRUE(planned->plan.proven_optimal());
    StatusOr<RoomPlanReferenceResult> reference = SolveRoomPlanByEnumeration(*mpc, in);
    ASSERT_TRUE(reference.ok()) << reference.status().message();
    ASSERT_GT(reference->schedules_solved, 3);
    const double best = reference->objective_dkk;
    EXPECT_NEAR(planned->plan.objective_dkk, best, 1e-5 * std::max(1.0, std::abs(best)) + 1e-4)
        << "instance " << instance;
  }
}

}  // namespace
}  // namespace heatmpc
