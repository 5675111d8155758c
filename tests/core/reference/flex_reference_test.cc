// The flex MPC against independent references: every feasible schedule solved by Ipopt on
// the sparse (state-variable) form with eq. 9.24's linear switching rows.
#include "core/reference/flex_reference.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "core/control/flex_mpc.h"
#include "core/control/internal/flex_problem.h"
#include "core/control/internal/flex_relaxation.h"
#include "tests/core/control/flex_test_support.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

using testing::DefaultHouse;
using testing::RandomInstance;
using testing::WithHorizon;

// Objectives are DKK of order 1-100; Ipopt leaves violations near 4e-5 (docs/solvers.md).
double Tolerance(double objective) { return 1e-5 * std::max(1.0, std::abs(objective)); }

TEST(FlexReference, EveryFixedScheduleMatchesIpopt) {
  const HouseConfig house = WithHorizon(DefaultHouse(), 8);
  StatusOr<SingleZoneModel> model = SingleZoneModel::Create(house.single_zone, 3600.0);
  ASSERT_TRUE(model.ok());
  int compared = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const FlexMpcInput in = RandomInstance(8, seed);
    StatusOr<FlexProblem> p = BuildFlexProblem(house, *model, in);
    ASSERT_TRUE(p.ok()) << p.status().message();
    for (uint32_t pattern : {0x00u, 0xFFu, 0x0Fu, 0xF1u, 0x3Cu}) {
      std::vector<int8_t> s(8);
      for (int j = 0; j < 8; ++j) s[j] = (pattern >> j) & 1u;
      FlexRelaxationResult mine = SolveFlexRelaxation(*p, s);
      ASSERT_TRUE(mine.converged) << "seed " << seed << " pattern " << pattern;
      StatusOr<FlexReferenceResult> ref = SolveFlexScheduleWithIpopt(house, in, s);
      ASSERT_TRUE(ref.ok()) << ref.status().message();
      EXPECT_NEAR(mine.objective_dkk, ref->objective_dkk, Tolerance(ref->objective_dkk))
          << "seed " << seed << " pattern " << pattern;
      EXPECT_NEAR(mine.lower_bound_dkk, mine.objective_dkk, 1e-6);
      ++compared;
    }
  }
  EXPECT_EQ(compared, 20);
}

TEST(FlexReference, BranchAndBoundEqualsEnumerationOnRandomShortHorizons) {
  int instances = 0;
  for (int horizon : {6, 7, 8}) {
    const HouseConfig house = WithHorizon(DefaultHouse(), horizon);
    StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
    ASSERT_TRUE(mpc.ok());
    for (unsigned seed = 100; seed < 104; ++seed) {
      const FlexMpcInput in = RandomInstance(horizon, seed + 10 * horizon);
      StatusOr<FlexMpcResult> mine = mpc->Solve(in, {.time_budget_ms = 600000.0});  // no wall clock
      ASSERT_TRUE(mine.ok()) << mine.status().message();
      EXPECT_TRUE(mine->proven_optimal()) << SolveOutcomeName(mine->outcome);
      StatusOr<FlexReferenceResult> ref = SolveFlexByEnumeration(house, in);
      ASSERT_TRUE(ref.ok()) << ref.status().message();
      EXPECT_GT(ref->schedules_solved, 1);
      EXPECT_NEAR(mine->objective_dkk, ref->objective_dkk, Tolerance(ref->objective_dkk))
          << "horizon " << horizon << " seed " << seed;
      std::vector<int8_t> schedule;
      for (const FlexHourPlan& h : mine->hours) schedule.push_back(h.heat_pump_on ? 1 : 0);
      EXPECT_TRUE(FlexScheduleRespectsRules(house, in.heat_pump_on_history, schedule))
          << "history " << ::testing::PrintToString(in.heat_pump_on_history) << " schedule "
          << ::testing::PrintToString(std::vector<int>(schedule.begin(), schedule.end()));
      ++instances;
    }
  }
  EXPECT_EQ(instances, 12);
}

// Import and export apart (docs/flex-mpc.md, "Import and export"): with PV and an export
// price (some above the import price, some negative: both clamped the same way by the
// reference, which writes the money on the grid and electric power of its own), the
// proven optimum equals the best of all schedules enumerated with Ipopt.
TEST(FlexReference, BranchAndBoundEqualsEnumerationWithExportPrices) {
  int instances = 0, exported = 0;
  for (int horizon : {6, 7}) {
    const HouseConfig house = WithHorizon(DefaultHouse(), horizon);
    StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
    ASSERT_TRUE(mpc.ok());
    for (unsigned seed = 300; seed < 304; ++seed) {
      FlexMpcInput in = RandomInstance(horizon, seed + 10 * horizon);
      std::mt19937 rng(seed * 17 + horizon);
      std::uniform_real_distribution<double> pv(0.0, 2500.0), share(-0.3, 1.3);
      for (int j = 0; j < horizon; ++j) {
        in.pv_power_w[j] = pv(rng);
        in.export_price_dkk_per_kwh.push_back(share(rng) * in.price_dkk_per_kwh[j]);
      }
      StatusOr<FlexMpcResult> mine = mpc->Solve(in, {.time_budget_ms = 600000.0});
      ASSERT_TRUE(mine.ok()) << mine.status().message();
      EXPECT_TRUE(mine->proven_optimal()) << SolveOutcomeName(mine->outcome);
      StatusOr<FlexReferenceResult> ref = SolveFlexByEnumeration(house, in);
      ASSERT_TRUE(ref.ok()) << ref.status().message();
      EXPECT_NEAR(mine->objective_dkk, ref->objective_dkk, Tolerance(ref->objective_dkk))
          << "horizon " << horizon << " seed " << seed;
      double income = 0.0;
      for (int j = 0; j < horizon; ++j) {
        const FlexHourPlan& p = mine->hours[j];
        EXPECT_LE(p.export_power_w, in.pv_power_w[j] + 1e-9) << "export never above the PV";
        EXPECT_NEAR(p.export_power_w, std::max(0.0, in.pv_power_w[j] - p.electric_power_w), 1e-9);
        income += p.export_price_dkk_per_kwh * p.export_power_w / 1000.0;
        exported += p.export_power_w > 1.0;
      }
      EXPECT_NEAR(mine->export_income_dkk, income, 1e-9);
      ++instances;
    }
  }
  EXPECT_EQ(instances, 8);
  EXPECT_GT(exported, 0) << "some PV is exported, so the test sees the export term";
}

// The grid operator's limits are exact constraints of the branch and bound: with lock
// windows (fixed off, off time for the minimum off-time) and caps (P_e <= cap; below
// P_e,min off), the proven optimum equals the best of all schedules enumerated with Ipopt
// on the sparse form, which takes the limits as bounds of its own.
TEST(FlexReference, BranchAndBoundEqualsEnumerationWithLockWindowsAndCaps) {
  int instances = 0, binding_caps = 0;
  for (int horizon : {6, 7, 8}) {
    const HouseConfig house = WithHorizon(DefaultHouse(), horizon);
    StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
    ASSERT_TRUE(mpc.ok());
    for (unsigned seed = 200; seed < 204; ++seed) {
      FlexMpcInput in = RandomInstance(horizon, seed + 10 * horizon);
      std::mt19937 rng(seed * 31 + horizon);
      std::uniform_int_distribution<int> start(0, horizon - 2), length(1, 2);
      in.heat_pump_locked.assign(horizon, false);
      const int lock_from = start(rng), lock_to = std::min(horizon, lock_from + length(rng));
      for (int j = lock_from; j < lock_to; ++j) in.heat_pump_locked[j] = true;
      // Caps: none, tight, one below the minimum electric power, and one at it.
      const double caps[] = {std::numeric_limits<double>::infinity(), 700.0, 500.0, 200.0, 250.0};
      std::uniform_int_distribution<int> pick(0, 4);
      for (int j = 0; j < horizon; ++j) in.electric_power_max_w.push_back(caps[pick(rng)]);
      StatusOr<FlexMpcResult> mine = mpc->Solve(in, {.time_budget_ms = 600000.0});
      ASSERT_TRUE(mine.ok()) << mine.status().message();
      EXPECT_TRUE(mine->proven_optimal()) << SolveOutcomeName(mine->outcome);
      StatusOr<FlexReferenceResult> ref = SolveFlexByEnumeration(house, in);
      ASSERT_TRUE(ref.ok()) << ref.status().message();
      EXPECT_GT(ref->schedules_solved, 0);
      EXPECT_NEAR(mine->objective_dkk, ref->objective_dkk, Tolerance(ref->objective_dkk))
          << "horizon " << horizon << " seed " << seed;
      std::vector<int8_t> schedule;
      for (int j = 0; j < horizon; ++j) {
        const FlexHourPlan& p = mine->hours[j];
        schedule.push_back(p.heat_pump_on ? 1 : 0);
        EXPECT_FALSE(p.heat_pump_on && FlexStepForcedOff(house, in, j)) << "step " << j;
        EXPECT_LE(p.electric_power_w, in.electric_power_max_w[j] + 1e-9) << "step " << j;
        binding_caps += p.heat_pump_on && p.electric_power_w > in.electric_power_max_w[j] - 1e-6;
      }
      EXPECT_TRUE(FlexScheduleRespectsRules(house, in.heat_pump_on_history, schedule));
      ++instances;
    }
  }
  EXPECT_EQ(instances, 12);
  EXPECT_GT(binding_caps, 0) << "some cap binds, so the test sees the bound";
}

}  // namespace
}  // namespace heatmpc
