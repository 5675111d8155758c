// The comfort MPC against the independent Ipopt enumeration (docs/solvers.md: compare the
// objective with a relative tolerance and the valve pattern, not bit for bit).
#include "core/reference/comfort_reference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/reference/comfort_instances.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

double RelativeDifference(double a, double b) {
  return std::abs(a - b) / std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

// Our optimum equals the reference's to 1e-6 relative, and our valve pattern is the
// reference's, or another pattern whose reference objective ties within 1e-6.
void ExpectMatchesReference(const ComfortMpc& mpc, const ComfortMpcInputs& in,
                            const ComfortMpcResult& ours, const ComfortReferenceResult& ref) {
  EXPECT_TRUE(ours.proven_optimal());
  EXPECT_LT(RelativeDifference(ours.objective, ref.objective), 1e-6)
      << "ours " << ours.objective << " reference " << ref.objective;
  int64_t ours_index = 0;
  for (int i = 0; i < mpc.model().room_count(); ++i) {
    if (ours.valves_open[i]) ours_index |= int64_t{1} << i;
  }
  EXPECT_LT(RelativeDifference(ref.objective_by_valves[ours_index], ref.objective), 1e-6)
      << "our valve pattern is not optimal for the reference";
  (void)in;
}

TEST(ComfortReference, SmallHousesMatchIpoptEnumeration) {
  // 5-room random RC houses: 32 Ipopt solves per instance, so many instances are cheap.
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const HouseConfig house = MakeRandomRcHouse(testing::DefaultHouse(), 5, 500 + seed);
    StatusOr<ComfortMpc> mpc = ComfortMpc::Create(house);
    ASSERT_TRUE(mpc.ok()) << mpc.status().message();
    const ComfortMpcInputs in = MakeRandomComfortInputs(*mpc, seed);
    StatusOr<ComfortMpcResult> ours = mpc->Solve(in, {.time_budget_ms = 1e9});  // no wall clock
    StatusOr<ComfortReferenceResult> ref = SolveComfortByIpoptEnumeration(*mpc, in);
    ASSERT_TRUE(ours.ok() && ref.ok()) << ref.status().message();
    SCOPED_TRACE("seed " + std::to_string(seed));
    ExpectMatchesReference(*mpc, in, *ours, *ref);
    // Every fixed-valve QP of ours equals Ipopt's, not only the best one.
    for (int64_t b = 0; b < 32; ++b) {
      std::vector<bool> valves(5);
      for (int i = 0; i < 5; ++i) valves[i] = (b >> i) & 1;
      StatusOr<ComfortMpcResult> leaf = mpc->SolveForValves(in, valves);
      ASSERT_TRUE(leaf.ok());
      EXPECT_LT(RelativeDifference(leaf->objective, ref->objective_by_valves[b]), 1e-6)
          << "valves " << b;
    }
  }
}

TEST(ComfortReference, WarmFloorPlanMatchesIpoptWithNonNegativeHeat) {
  // Where P_h >= 0 binds (warm floors, rooms above reference), Ipopt on the full-space
  // problem for our valve pattern reaches our objective, and its own plan keeps P_h >= 0.
  StatusOr<ComfortMpc> mpc = ComfortMpc::Create(testing::DefaultHouse());
  ASSERT_TRUE(mpc.ok());
  ComfortMpcInputs in = MakeRandomComfortInputs(*mpc, 21);
  const int n = mpc->model().room_count();
  in.state_k.head(n).setConstant(in.state_k.head(n).maxCoeff());
  in.state_k.tail(n) = in.room_reference_k.array() + 2.0;
  StatusOr<ComfortMpcResult> ours = mpc->Solve(in, {.time_budget_ms = 1e9});  // no wall clock
  ASSERT_TRUE(ours.ok());
  Eigen::VectorXd supply;
  StatusOr<double> ipopt = SolveComfortValvesWithIpopt(*mpc, in, ours->valves_open, &supply);
  ASSERT_TRUE(ipopt.ok()) << ipopt.status().message();
  EXPECT_LT(RelativeDifference(ours->objective, *ipopt), 1e-6)
      << "ours " << ours->objective << " Ipopt " << *ipopt;
  const ComfortMpcResult theirs = mpc->Evaluate(in, ours->valves_open, supply);
  EXPECT_GE(theirs.heat_power_w.minCoeff(), -1e-3) << theirs.heat_power_w.transpose();
  EXPECT_GE(ours->heat_power_w.minCoeff(), -1e-6) << ours->heat_power_w.transpose();
}

TEST(ComfortReference, DefaultHouseMatchesIpoptEnumeration) {
  // One full 2048-vector Ipopt enumeration of the 11-room house: the expensive part of CI.
  StatusOr<ComfortMpc> mpc = ComfortMpc::Create(testing::DefaultHouse());
  ASSERT_TRUE(mpc.ok());
  for (uint64_t seed : {7u}) {
    const ComfortMpcInputs in = MakeRandomComfortInputs(*mpc, seed);
    StatusOr<ComfortMpcResult> ours = mpc->Solve(in, {.time_budget_ms = 1e9});  // no wall clock
    StatusOr<ComfortReferenceResult> ref = SolveComfortByIpoptEnumeration(*mpc, in);
    ASSERT_TRUE(ours.ok() && ref.ok()) << ref.status().message();
    SCOPED_TRACE("seed " + std::to_string(seed));
    ExpectMatchesReference(*mpc, in, *ours, *ref);
  }
}

}  // namespace
}  // namespace heatmpc
