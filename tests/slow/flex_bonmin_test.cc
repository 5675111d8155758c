// Slow (label "slow", skipped by CI): the flex MPC at 24 h against Bonmin B-BB on the whole
// MINLP in the sparse form. Bonmin often does not prove optimality within its limit on
// this problem (issue 3); only instances where it does are compared, and a plan Bonmin
// found but did not prove must not beat ours.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace heatmpc
