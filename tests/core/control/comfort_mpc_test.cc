#include "core/control/comfort_mpc.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/units.h"
#include "core/control/comfort_instances.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

const ComfortMpc& DefaultMpc() {
  static const ComfortMpc mpc = *ComfortMpc::Create(testing::DefaultHouse());
  return mpc;
}

double RelativeDifference(double a, double b) {
  return std::abs(a - b) / std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

TEST(ComfortMpc, QpObjectiveEqualsSimulatedCost) {
  // The condensed QP (lifted matrices) and a simulation with MultiZoneModel::Step must
  // agree on V for the same inputs.
  const ComfortMpc& mpc = DefaultMpc();
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const ComfortMpcInputs in = MakeRandomComfortInputs(mpc, seed);
    std::vector<bool> valves(mpc.model().room_count());
    for (size_t i = 0; i < valves.size(); ++i) valves[i] = ((seed + i) % 3) != 0;
    StatusOr<ComfortMpcResult> r = mpc.SolveForValves(in, valves);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_TRUE(r->proven_optimal);
    EXPECT_LT(RelativeDifference(r->objective, r->cost.total), 1e-9)
        << r->objective << " vs " << r->cost.total;
  }
}

TEST(ComfortMpc, BranchAndBoundMatchesEnumerationWithOwnQp) {
  const ComfortMpc& mpc = DefaultMpc();
  for (uint64_t seed = 100; seed < 106; ++seed) {
    const ComfortMpcInputs in = MakeRandomComfortInputs(mpc, seed);
    StatusOr<ComfortMpcResult> bnb = mpc.Solve(in);
    StatusOr<ComfortMpcResult> all = mpc.Solve(in, {.exhaustive = true});
    ASSERT_TRUE(bnb.ok() && all.ok());
    EXPECT_TRUE(bnb->proven_optimal);
    EXPECT_EQ(all->qps_solved, 1 + (int64_t{1} << mpc.model().room_count()));
    EXPECT_LT(RelativeDifference(bnb->objective, all->objective), 1e-9) << "seed " << seed;
    std::printf("seed %llu: nodes %lld qps %lld  %.2f ms (exhaustive %.2f ms)\n",
                static_cast<unsigned long long>(seed), static_cast<long long>(bnb->nodes),
                static_cast<long long>(bnb->qps_solved), bnb->solve_time_ms, all->solve_time_ms);
  }
}

}  // namespace
}  // namespace heatmpc
