// Slow (label "slow", skipped by CI): the comfort MPC on seeded instances of the default
// house against Bonmin B-BB on the whole MIQP in the thesis's MLD form (eqs. 8.19-8.32,
// comfort_bonmin.h). Objective to 1e-6 relative and the valve pattern (or, on a tie within
// 1e-6, our pattern's own optimum equal to Bonmin's).
#include "core/reference/comfort_bonmin.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/common/units.h"
#include "core/control/comfort_mpc.h"
#include "core/reference/comfort_instances.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

double RelativeDifference(double a, double b) {
  return std::abs(a - b) / std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

TEST(ComfortBonmin, BranchAndBoundEqualsBonminBbOnDefaultHouse) {
  StatusOr<ComfortMpc> mpc = ComfortMpc::Create(testing::DefaultHouse());
  ASSERT_TRUE(mpc.ok());
  const int n = mpc->model().room_count();
  int compared = 0;
  for (uint64_t seed : {11u, 12u, 13u, 14u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const ComfortMpcInputs in = MakeRandomComfortInputs(*mpc, seed);
    StatusOr<ComfortMpcResult> ours = mpc->Solve(in, {.time_budget_ms = 1e9});
    ASSERT_TRUE(ours.ok()) << ours.status().message();
    ASSERT_TRUE(ours->proven_optimal());
    StatusOr<ComfortBonminResult> bonmin = SolveComfortWithBonmin(*mpc, in, 600.0);
    ASSERT_TRUE(bonmin.ok()) << bonmin.status().message();
    // The MLD form is equivalent only while floors stay inside its big-M box.
    const double floor_lo_k = KelvinFromCelsius(bonmin->floor_envelope_lo_c);
    const double floor_hi_k = KelvinFromCelsius(bonmin->floor_envelope_hi_c);
    EXPECT_GT(ours->predicted_floor_temperature_k.minCoeff(), floor_lo_k);
    EXPECT_LT(ours->predicted_floor_temperature_k.maxCoeff(), floor_hi_k);
    int differing = 0;
    for (int i = 0; i < n; ++i) differing += ours->valves_open[i] != bonmin->valves_open[i];
    std::printf(
        "seed %llu: ours %.10g in %.2f ms, Bonmin B-BB %.10g in %.0f ms (%s), relative gap "
        "%.2e, %d valves differ\n",
        static_cast<unsigned long long>(seed), ours->objective, ours->solve_time_ms,
        bonmin->objective, bonmin->solve_time_ms, bonmin->optimal ? "proven" : "not proven",
        RelativeDifference(ours->objective, bonmin->objective), differing);
    // Bonmin's point is feasible for our problem, so ours can never be worse.
    EXPECT_LE(ours->objective, bonmin->objective * (1.0 + 1e-6));
    if (!bonmin->optimal) continue;
    ++compared;
    EXPECT_LT(RelativeDifference(ours->objective, bonmin->objective), 1e-6);
    if (differing > 0) {
      // A different pattern is only acceptable as an exact tie: Bonmin's pattern solved by
      // our QP must reach the same optimum.
      StatusOr<ComfortMpcResult> theirs = mpc->SolveForValves(in, bonmin->valves_open);
      ASSERT_TRUE(theirs.ok());
      EXPECT_LT(RelativeDifference(theirs->objective, ours->objective), 1e-6);
    }
  }
  std::printf("Bonmin proved optimality on %d of 4 instances\n", compared);
  EXPECT_GE(compared, 1);
}

}  // namespace
}  // namespace heatmpc
