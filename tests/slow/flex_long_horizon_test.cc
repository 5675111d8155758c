// The flex MPC on a 96 h horizon (labelled slow: a few seconds to minutes depending on the
// machine's load; speed is measured by `heatmpc bench flex`, not here).
#include <gtest/gtest.h>

#include "core/control/flex_mpc.h"
#include "core/reference/flex_reference.h"
#include "tests/core/control/flex_test_support.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

using testing::DefaultHouse;
using testing::RandomInstance;
using testing::WithHorizon;

TEST(FlexMpcSlow, SolvesA96HourHorizon) {
  // A generous budget so the proof does not depend on how loaded the machine is.
  HouseConfig house = WithHorizon(DefaultHouse(), 96);
  house.flex_mpc.time_budget_ms = 120000.0;
  const FlexMpcInput in = RandomInstance(96, 3);
  StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
  ASSERT_TRUE(mpc.ok()) << mpc.status().message();
  StatusOr<FlexMpcResult> r = mpc->Solve(in, {.time_budget_ms = 600000.0});
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->hours.size(), 96u);
  EXPECT_TRUE(r->proven_optimal()) << SolveOutcomeName(r->outcome);
  std::vector<int8_t> schedule;
  for (const FlexHourPlan& h : r->hours) schedule.push_back(h.heat_pump_on ? 1 : 0);
  EXPECT_TRUE(FlexScheduleRespectsRules(house, in.heat_pump_on_history, schedule));
  EXPECT_NEAR(r->lower_bound_dkk, r->objective_dkk, house.flex_mpc.optimality_gap_dkk + 1e-9);
}

}  // namespace
}  // namespace heatmpc
