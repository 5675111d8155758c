#pragma once
// Solves a convex QP with Ipopt (interior point, MUMPS), as an independent reference for
// our own solvers (docs/solvers.md): the same problem form as DenseQp plus equality rows,
//
//   minimise    1/2 x^T H x + g^T x
//   subject to  A x = b,   G x <= h,   lower <= x <= upper.
//
// H may be positive semidefinite here. Matrices are given dense; only their nonzero
// entries are passed to Ipopt as the sparsity pattern. Holds IpoptProcessMutex() for the
// whole solve (two Ipopt solves at once crash in MUMPS); Ipopt's exceptions are caught.
//
// Thread-safety: safe to call from several threads; calls are serialised.

#include <Eigen/Dense>

#include "core/common/status.h"

namespace heatmpc {

struct IpoptQp {
  Eigen::MatrixXd hessian;           // n x n, symmetric PSD
  Eigen::VectorXd gradient;          // n
  Eigen::MatrixXd equality;          // A, p x n (p may be 0)
  Eigen::VectorXd equality_rhs;      // b, p
  Eigen::MatrixXd inequality;        // G, m x n (m may be 0)
  Eigen::VectorXd inequality_bound;  // h, m
  Eigen::VectorXd lower;             // n; -infinity for none
  Eigen::VectorXd upper;             // n; +infinity for none
};

struct IpoptQpOptions {
  double tolerance = 1e-10;  // Ipopt "tol"
  int max_iterations = 500;
};

struct IpoptQpResult {
  Eigen::VectorXd x;
  double objective = 0.0;
  int iterations = 0;
};

// Returns Internal or Unavailable when Ipopt does not report success (the message names
// Ipopt's return status).
StatusOr<IpoptQpResult> SolveQpWithIpopt(const IpoptQp& qp, const Eigen::VectorXd& x_start,
                                         const IpoptQpOptions& options = {});

}  // namespace heatmpc
