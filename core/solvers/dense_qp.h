#pragma once
// A small dense convex QP solver (primal active-set method, Nocedal & Wright, Numerical
// Optimization, 2nd ed., algorithm 16.3), written for the comfort MPC's fixed-valve
// subproblems (a handful of variables, tens of constraints):
//
//   minimise    1/2 x^T H x + g^T x
//   subject to  G x <= h                  (m general inequalities)
//               lower <= x <= upper       (bounds; +-infinity allowed)
//
// H must be symmetric positive definite (the EQP at every iteration is then uniquely
// solvable). The method needs a feasible starting point, which the caller supplies (the
// comfort MPC always has one: any supply temperature in range with the floor slacks set to
// the current violations). Bounds are handled by fixing variables, so each iteration solves
// a KKT system only over the free variables and the active general constraints.
//
// Thread-safety: stateless functions; safe to call from several threads at once.

#include <Eigen/Dense>
#include <vector>

namespace heatmpc {

struct DenseQp {
  Eigen::MatrixXd hessian;           // H, n x n, symmetric positive definite
  Eigen::VectorXd gradient;          // g, n
  Eigen::MatrixXd inequality;        // G, m x n (m may be 0)
  Eigen::VectorXd inequality_bound;  // h, m
  Eigen::VectorXd lower;             // n; -infinity for none
  Eigen::VectorXd upper;             // n; +infinity for none
};

struct DenseQpOptions {
  // A constraint counts as active (and a multiplier as nonnegative) within this tolerance.
  double feasibility_tolerance = 1e-9;
  // Iteration cap; 0 means 10 * (n + m) + 50.
  int max_iterations = 0;
  // Also put the general constraints active at x_start into the initial working set (as
  // far as they stay linearly independent on the free variables). A start on the optimal
  // active set of a similar problem (warm start) then needs one or two iterations.
  bool start_with_active_rows = false;
};

enum class DenseQpStatus {
  kOptimal,
  kInfeasibleStart,  // the starting point violates a constraint by more than the tolerance
  kMaxIterations,    // the cap was hit (degenerate cycling); x is feasible but not optimal
  kNumericalError,   // a KKT system could not be solved
};
const char* DenseQpStatusName(DenseQpStatus status);

struct DenseQpResult {
  DenseQpStatus status = DenseQpStatus::kNumericalError;
  Eigen::VectorXd x;
  double objective = 0.0;  // 1/2 x^T H x + g^T x
  int iterations = 0;
  // Lagrange multipliers at the solution (>= 0): general constraints and bounds
  // (bound_multiplier > 0 at an upper bound, < 0 at a lower bound).
  Eigen::VectorXd inequality_multiplier;
  Eigen::VectorXd bound_multiplier;
};

// Solves the QP from the feasible point x_start.
DenseQpResult SolveDenseQp(const DenseQp& qp, const Eigen::VectorXd& x_start,
                           const DenseQpOptions& options = {});

}  // namespace heatmpc
