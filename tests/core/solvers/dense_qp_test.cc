#include "core/solvers/dense_qp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "core/solvers/ipopt_qp.h"

namespace heatmpc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A random strictly convex QP with a known feasible point x_feasible: general rows are
// h = G x_feasible + nonnegative slack, and some bounds are tight at x_feasible, so the
// optimum typically has several active constraints of both kinds.
struct RandomQp {
  DenseQp qp;
  Eigen::VectorXd x_feasible;
};

RandomQp MakeRandomQp(int n, int m, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  RandomQp r;
  Eigen::MatrixXd factor(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) factor(i, j) = normal(rng);
  r.qp.hessian = factor * factor.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  r.qp.gradient.resize(n);
  for (int j = 0; j < n; ++j) r.qp.gradient(j) = 10.0 * normal(rng);
  r.x_feasible.resize(n);
  for (int j = 0; j < n; ++j) r.x_feasible(j) = normal(rng);
  r.qp.inequality.resize(m, n);
  r.qp.inequality_bound.resize(m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) r.qp.inequality(i, j) = normal(rng);
    r.qp.inequality_bound(i) = r.qp.inequality.row(i).dot(r.x_feasible) + uniform(rng);
  }
  r.qp.lower.resize(n);
  r.qp.upper.resize(n);
  for (int j = 0; j < n; ++j) {
    const double u = uniform(rng);
    r.qp.lower(j) = u < 0.2 ? -kInf : r.x_feasible(j) - (u < 0.4 ? 0.0 : uniform(rng));
    const double w = uniform(rng);
    r.qp.upper(j) = w < 0.2 ? kInf : r.x_feasible(j) + (w < 0.4 ? 0.0 : uniform(rng));
  }
  return r;
}

TEST(DenseQp, UnconstrainedMinimumIsNewtonStep) {
  DenseQp qp;
  qp.hessian = Eigen::Matrix2d{{2.0, 0.5}, {0.5, 1.0}};
  qp.gradient = Eigen::Vector2d{-1.0, 3.0};
  qp.inequality.resize(0, 2);
  qp.inequality_bound.resize(0);
  qp.lower = Eigen::Vector2d::Constant(-kInf);
  qp.upper = Eigen::Vector2d::Constant(kInf);
  const DenseQpResult r = SolveDenseQp(qp, Eigen::Vector2d::Zero());
  ASSERT_EQ(r.status, DenseQpStatus::kOptimal);
  const Eigen::Vector2d expected = -qp.hessian.ldlt().solve(qp.gradient);
  EXPECT_NEAR((r.x - expected).norm(), 0.0, 1e-12);
}

TEST(DenseQp, RejectsInfeasibleStart) {
  DenseQp qp;
  qp.hessian = Eigen::Matrix2d::Identity();
  qp.gradient = Eigen::Vector2d::Zero();
  qp.inequality = Eigen::RowVector2d{1.0, 1.0};
  qp.inequality_bound = Eigen::VectorXd::Constant(1, 1.0);
  qp.lower = Eigen::Vector2d::Constant(-kInf);
  qp.upper = Eigen::Vector2d::Constant(kInf);
  EXPECT_EQ(SolveDenseQp(qp, Eigen::Vector2d{1.0, 1.0}).status, DenseQpStatus::kInfeasibleStart);
}

TEST(DenseQp, MatchesIpoptOnRandomQps) {
  std::mt19937_64 rng(20240607);
  int with_active_general = 0;
  for (int instance = 0; instance < 40; ++instance) {
    const int n = 2 + instance % 12;
    const int m = (instance * 7) % 25;
    const RandomQp r = MakeRandomQp(n, m, rng);
    const DenseQpResult mine = SolveDenseQp(r.qp, r.x_feasible);
    ASSERT_EQ(mine.status, DenseQpStatus::kOptimal) << "instance " << instance;

    IpoptQp reference{r.qp.hessian,       r.qp.gradient,   Eigen::MatrixXd(0, n),
                      Eigen::VectorXd(0), r.qp.inequality, r.qp.inequality_bound,
                      r.qp.lower,         r.qp.upper};
    StatusOr<IpoptQpResult> ipopt = SolveQpWithIpopt(reference, r.x_feasible);
    ASSERT_TRUE(ipopt.ok()) << ipopt.status().message();
    EXPECT_NEAR(mine.objective, ipopt->objective, 1e-7 * (1.0 + std::abs(ipopt->objective)))
        << "instance " << instance;
    EXPECT_LT((mine.x - ipopt->x).lpNorm<Eigen::Infinity>(), 1e-5) << "instance " << instance;
    // Our solution is feasible to the tolerance and satisfies KKT sign conditions.
    if (m > 0) {
      EXPECT_LE((r.qp.inequality * mine.x - r.qp.inequality_bound).maxCoeff(), 1e-9);
      EXPECT_GE(mine.inequality_multiplier.minCoeff(), -1e-9);
      if (mine.inequality_multiplier.maxCoeff() > 1e-6) ++with_active_general;
    }
    EXPECT_TRUE(((mine.x - r.qp.lower).array() >= -1e-12).all());
    EXPECT_TRUE(((r.qp.upper - mine.x).array() >= -1e-12).all());
  }
  // The instances must exercise active general constraints, not only bounds.
  EXPECT_GT(with_active_general, 10);
}

TEST(DenseQp, StartWithActiveRowsSavesIterationsAtAWarmStart) {
  // start_with_active_rows: started at the optimum (its active rows tight), the method
  // returns the same point and, summed over the instances, needs fewer iterations than
  // without the option (which adds one active row per iteration); from the ordinary
  // feasible start it still reaches the cold-start optimum.
  std::mt19937_64 rng(77);
  int warm_iterations = 0, plain_iterations = 0;
  for (int instance = 0; instance < 40; ++instance) {
    const int n = 2 + instance % 12;
    const int m = (instance * 7) % 25;
    const RandomQp r = MakeRandomQp(n, m, rng);
    const DenseQpResult cold = SolveDenseQp(r.qp, r.x_feasible);
    ASSERT_EQ(cold.status, DenseQpStatus::kOptimal);
    DenseQpOptions warm;
    warm.start_with_active_rows = true;
    const DenseQpResult again = SolveDenseQp(r.qp, cold.x, warm);
    const DenseQpResult plain = SolveDenseQp(r.qp, cold.x);
    ASSERT_EQ(again.status, DenseQpStatus::kOptimal) << "instance " << instance;
    ASSERT_EQ(plain.status, DenseQpStatus::kOptimal) << "instance " << instance;
    EXPECT_LT((again.x - cold.x).lpNorm<Eigen::Infinity>(), 1e-9) << "instance " << instance;
    warm_iterations += again.iterations;
    plain_iterations += plain.iterations;
    const DenseQpResult from_start = SolveDenseQp(r.qp, r.x_feasible, warm);
    ASSERT_EQ(from_start.status, DenseQpStatus::kOptimal);
    EXPECT_NEAR(from_start.objective, cold.objective, 1e-9 * (1.0 + std::abs(cold.objective)));
  }
  std::printf("iterations from the optimum: %d with active rows, %d without\n", warm_iterations,
              plain_iterations);
  EXPECT_LT(warm_iterations, plain_iterations);
}

}  // namespace
}  // namespace heatmpc
