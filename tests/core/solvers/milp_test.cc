// The MILP branch and bound (core/solvers/milp.h) on problems whose optimum is known.
#include "core/solvers/milp.h"

#include <gtest/gtest.h>

namespace heatmpc {
namespace {

// max 5 a + 4 b + 3 c + 2 d  s.t.  2 a + 3 b + c + 2 d <= 5, binaries. The LP relaxation
// takes c, a and two thirds of b (10.67); the optimum is a + c + d (10), not a + b (9).
TEST(Milp, FindsTheKnapsackOptimumAndProvesIt) {
  MilpProblem p;
  const double value[] = {5, 4, 3, 2}, weight[] = {2, 3, 1, 2};
  std::vector<int> x;
  for (int i = 0; i < 4; ++i) x.push_back(p.AddColumn(0.0, 1.0, -value[i], true));
  const int row = p.AddRow(-kMilpInfinity, 5.0);
  for (int i = 0; i < 4; ++i) p.Add(row, x[i], weight[i]);
  StatusOr<MilpResult> r = SolveMilp(p);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->status, MilpStatus::kOptimal);
  EXPECT_NEAR(r->objective, -10.0, 1e-9);
  EXPECT_NEAR(r->best_bound, -10.0, 1e-6);
  EXPECT_EQ(r->values[x[0]], 1.0);
  EXPECT_EQ(r->values[x[1]], 0.0);
  EXPECT_EQ(r->values[x[2]], 1.0);
  EXPECT_EQ(r->values[x[3]], 1.0);
  EXPECT_LE(p.MaxViolation(r->values), 1e-9);
}

TEST(Milp, MixedColumnsAndAnEqualityRow) {
  // min y - 2 z  s.t.  y + z = 2.5, z integer in [0, 2], y >= 0: z = 2, y = 0.5.
  MilpProblem p;
  const int y = p.AddColumn(0.0, kMilpInfinity, 1.0);
  const int z = p.AddColumn(0.0, 2.0, -2.0, true);
  const int row = p.AddRow(2.5, 2.5);
  p.Add(row, y, 1.0);
  p.Add(row, z, 1.0);
  StatusOr<MilpResult> r = SolveMilp(p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, MilpStatus::kOptimal);
  EXPECT_NEAR(r->values[y], 0.5, 1e-9);
  EXPECT_EQ(r->values[z], 2.0);
  EXPECT_NEAR(r->objective, -3.5, 1e-9);
}

TEST(Milp, ReportsInfeasibleAndRefusesMalformedProblems) {
  MilpProblem p;
  const int x = p.AddColumn(0.0, 1.0, 1.0, true);
  const int row = p.AddRow(2.0, kMilpInfinity);  // x >= 2 with x binary
  p.Add(row, x, 1.0);
  StatusOr<MilpResult> r = SolveMilp(p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, MilpStatus::kInfeasible);
  EXPECT_FALSE(r->has_solution());

  // x in [0, 1] with 0.5 <= x <= 0.7 and x integer: the relaxation is feasible, no integer is.
  MilpProblem q;
  const int w = q.AddColumn(0.0, 1.0, 1.0, true);
  const int band = q.AddRow(0.5, 0.7);
  q.Add(band, w, 1.0);
  r = SolveMilp(q);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->status, MilpStatus::kInfeasible);

  MilpProblem bad;
  bad.AddColumn(1.0, 0.0, 0.0);
  StatusOr<MilpResult> refused = SolveMilp(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("column 0"), std::string::npos);
}

}  // namespace
}  // namespace heatmpc
