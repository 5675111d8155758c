#pragma once
// Zero-order-hold discretisation of a continuous linear system xdot = A x + B u
// (thesis eq. 3.23 and 4.8).
//
// The thesis writes B_d = A^-1 (A_d - I) B, which needs A invertible. We use the exact
// augmented-matrix exponential instead (docs/solvers.md):
//   expm([[A, B], [0, 0]] * T_s) = [[A_d, B_d], [0, I]]
// which equals the thesis's formula whenever A is invertible and also works when it is
// not (a zone without ambient coupling makes A singular).

#include <Eigen/Dense>

namespace heatmpc {

struct DiscreteLinearSystem {
  Eigen::MatrixXd a_d;  // n x n, e^{A T_s}
  Eigen::MatrixXd b_d;  // n x m, integral_0^T_s e^{A t} dt B
};

// a: n x n, b: n x m, sample_time_s > 0.
DiscreteLinearSystem DiscretiseZeroOrderHold(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                             double sample_time_s);

}  // namespace heatmpc
