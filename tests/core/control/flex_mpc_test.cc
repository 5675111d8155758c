#include "core/control/flex_mpc.h"

#include <gtest/gtest.h>

#include "tests/core/control/flex_test_support.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

using testing::DefaultHouse;

TEST(FlexMpc, SolvesAColdFlatDayToProvenOptimality) {
  StatusOr<FlexMpc> mpc = FlexMpc::Create(DefaultHouse());
  ASSERT_TRUE(mpc.ok()) << mpc.status().message();
  StatusOr<FlexMpcResult> r = mpc->Solve(testing::FlatDay(24, 0.0, 1.5));
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(r->proven_optimal) << r->note;
  ASSERT_EQ(r->hours.size(), 24u);
  for (const FlexHourPlan& h : r->hours) {
    std::printf("%d %.0f %.0f %.2f %.2f\n", h.heat_pump_on, h.heat_power_w, h.electric_power_w,
                h.mean_room_temperature_k - 273.15, h.floor_temperature_k - 273.15);
  }
  std::printf("cost %.4f lb %.4f nodes %d solves %d ms %.2f\n", r->total_cost_dkk,
              r->lower_bound_dkk, r->nodes, r->convex_solves, r->solve_time_ms);
}

}  // namespace
}  // namespace heatmpc
