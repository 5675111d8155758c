// Slow (label "slow", skipped by CI): the flex MPC at 24 h against Bonmin B-BB on the whole
// MINLP in the sparse form. Bonmin often does not prove optimality within its limit on
// this problem (issue 3); only instances where it does are compared, and a plan Bonmin
// found but did not prove must not beat ours.
#include <gtest/gtest.h>

#include <limits>

#include "core/control/flex_mpc.h"
#include "core/reference/flex_reference.h"
#include "tests/core/control/flex_test_support.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

TEST(FlexBonmin, BranchAndBoundEqualsBonminBbAt24Hours) {
  const HouseConfig& house = testing::DefaultHouse();
  StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
  ASSERT_TRUE(mpc.ok());
  int finished = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const FlexMpcInput in = testing::RandomInstance(24, 1000 + seed);
    StatusOr<FlexMpcResult> mine = mpc->Solve(in);
    ASSERT_TRUE(mine.ok());
    ASSERT_TRUE(mine->proven_optimal()) << SolveOutcomeName(mine->outcome);
    StatusOr<FlexReferenceResult> bonmin = SolveFlexWithBonmin(house, in, 120.0);
    if (!bonmin.ok()) {
      std::printf("seed %u: Bonmin gave no answer: %s\n", seed, bonmin.status().message().c_str());
      continue;
    }
    std::printf("seed %u: ours %.6f DKK in %.1f ms, Bonmin %.6f DKK in %.0f ms (%s)\n", seed,
                mine->objective_dkk, mine->solve_time_ms, bonmin->objective_dkk,
                bonmin->solve_time_ms, bonmin->optimal ? "proven" : "not proven");
    const double tol = 1e-5 * std::max(1.0, std::abs(bonmin->objective_dkk));
    EXPECT_LE(mine->objective_dkk, bonmin->objective_dkk + tol) << "seed " << seed;
    if (bonmin->optimal) {
      ++finished;
      EXPECT_NEAR(mine->objective_dkk, bonmin->objective_dkk, tol) << "seed " << seed;
    }
  }
  std::printf("Bonmin proved optimality on %d of 4 instances\n", finished);
}

// The same with grid limits: a 2 h lock and a 900 W cap over the evening, which Bonmin takes
// as bounds of the sparse form (locked steps delta = 0, P_e <= cap).
TEST(FlexBonmin, BranchAndBoundEqualsBonminBbAt24HoursWithGridLimits) {
  const HouseConfig& house = testing::DefaultHouse();
  StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
  ASSERT_TRUE(mpc.ok());
  int finished = 0;
  for (unsigned seed = 1; seed <= 2; ++seed) {
    FlexMpcInput in = testing::RandomInstance(24, 2000 + seed);
    in.heat_pump_locked.assign(24, false);
    in.heat_pump_locked[6] = in.heat_pump_locked[7] = true;
    in.electric_power_max_w.assign(24, std::numeric_limits<double>::infinity());
    for (int j = 12; j < 20; ++j) in.electric_power_max_w[j] = 900.0;
    StatusOr<FlexMpcResult> mine = mpc->Solve(in);
    ASSERT_TRUE(mine.ok()) << mine.status().message();
    ASSERT_TRUE(mine->proven_optimal()) << SolveOutcomeName(mine->outcome);
    StatusOr<FlexReferenceResult> bonmin = SolveFlexWithBonmin(house, in, 120.0);
    if (!bonmin.ok()) {
      std::printf("seed %u: Bonmin gave no answer: %s\n", seed, bonmin.status().message().c_str());
      continue;
    }
    std::printf("seed %u (grid limits): ours %.6f DKK in %.1f ms, Bonmin %.6f DKK in %.0f ms (%s)\n",
                seed, mine->objective_dkk, mine->solve_time_ms, bonmin->objective_dkk,
                bonmin->solve_time_ms, bonmin->optimal ? "proven" : "not proven");
    EXPECT_EQ(bonmin->schedule[6], 0);
    EXPECT_EQ(bonmin->schedule[7], 0);
    const double tol = 1e-5 * std::max(1.0, std::abs(bonmin->objective_dkk));
    EXPECT_LE(mine->objective_dkk, bonmin->objective_dkk + tol) << "seed " << seed;
    if (bonmin->optimal) {
      ++finished;
      EXPECT_NEAR(mine->objective_dkk, bonmin->objective_dkk, tol) << "seed " << seed;
    }
  }
  std::printf("Bonmin proved optimality on %d of 2 instances with grid limits\n", finished);
}

}  // namespace
}  // namespace heatmpc
