#pragma once
// The flex MPC's convex subproblem for one branch-and-bound node, solved by a tailored
// primal-dual interior-point method (Mehrotra predictor-corrector) on Eigen.
//
// Per step j with mode off, on or free, variables u = P_h, e = P_e, g = P_grid (kW) and,
// when free, delta in [0, 1]. Off steps have u = e = g = 0 and drop out. Constraints
// (all c(z) >= 0; at delta in {0, 1} they are exactly the stated model):
//   c1 = (k0 + c0 COP) delta + COP (c1 e + c2 e^2) - u   heat-pump curve, eq. 9.3/9.18 in
//                                                       the square-root-free form
//   c2 = e - P_e,min delta,  c3 = P_e,max,j delta - e   electric range, eq. 9.23, with
//                                                       P_e,max,j the grid's cap if lower
//   c4 = u - P_h,min delta                             an "on" step delivers heat
//   c5 = g - e + P_pv,  c6 = g                         eqs. 9.29-9.30
//   c7 = delta,  c8 = 1 - delta                        free steps only, eq. 9.16
// Objective: 1/2 u'Qu + q'u + constant + sum_j max(price_j, 0) step_h g_j (eq. 9.34).
// c1 is concave (c2 < 0) and everything else linear, so the feasible set is convex for any
// delta in [0, 1]; the switching rules are left to branching, so at a node this is a valid
// relaxation and its optimum a lower bound.
//
// Newton systems: the only coupling between steps is the dense Q on u, so each step's
// (e, g, delta) block is eliminated first (3x3) and one H x H Cholesky remains per
// iteration.
//
// Thread-safety: a pure function of its arguments.

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

#include "core/control/internal/flex_problem.h"

namespace heatmpc {

enum class FlexStepMode : int8_t { kFree = -1, kOff = 0, kOn = 1 };

struct FlexRelaxationResult {
  bool converged = false;
  double objective_dkk = 0.0;    // primal objective at the returned point
  double lower_bound_dkk = 0.0;  // Lagrangian value f - lambda'c (a bound up to the tolerance)
  Eigen::VectorXd heat_kw;       // H entries, 0 on off steps
  Eigen::VectorXd electric_kw;
  Eigen::VectorXd delta;  // 0/1 on fixed steps, the relaxed value on free ones
  int iterations = 0;
};

// mode[j] is -1 (free), 0 (off) or 1 (on); H entries.
FlexRelaxationResult SolveFlexRelaxation(const FlexProblem& problem,
                                         const std::vector<int8_t>& mode);

}  // namespace heatmpc
