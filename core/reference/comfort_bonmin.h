#pragma once
// Independent reference for the comfort MPC: the whole mixed-integer problem in the
// thesis's MLD form (eqs. 8.19-8.32), solved by Bonmin B-BB (docs/solvers.md: B-BB and B-OA are
// the algorithms that did not return wrong optima). Shares no code with ComfortMpc's
// condensed QPs or its branch and bound: states, auxiliaries and slacks are variables.
//
//   variables  T_out,l (l = 0..Hp-1), x_l (l = 1..Hp), binary v_i, z_f,l,i = T_f,l,i v_i and
//              z_out,l,i = T_out,l v_i (l = 0..Hp-1, eq. 8.21), floor slacks s_i, terminal
//              slacks gamma (N + 1, eq. 8.59)
//   dynamics   x_{l+1} = A_d x_l + E_d d_l + B_d K (z_out,l - z_f,l)     (eqs. 8.22-8.25)
//   heat       P_h,l = c sum_i qbar_i (z_out,l,i - a_i z_f,l,i) >= 0     (eq. 8.27, hard)
//   big-M      the four inequalities of eq. 8.31 per product, z = T v exactly for v in {0,1}
//              and T inside its bounds
//   cost       eq. 8.56 as in ComfortMpc (gamma^T S gamma explicit, softened floor band)
// Temperatures are in degrees Celsius inside the model (affine shift of the kelvin
// equations) so the big-M bounds and the relaxations are well scaled.
//
// The big-M form needs bounds on T_f (eq. 8.31, Table 8.1). The thesis uses the hard floor
// band, which our softening removes; we use a wider box, `floor_envelope_c` below, and the
// solution is only equivalent to ComfortMpc's while every floor trajectory of interest lies
// inside it (the slow test checks ComfortMpc's optimum does).
//
// Thread-safety: holds IpoptProcessMutex() for the whole solve; callable from any thread.

#include <vector>

#include "core/common/status.h"
#include "core/control/comfort_mpc.h"

namespace heatmpc {

struct ComfortBonminResult {
  std::vector<bool> valves_open;
  Eigen::VectorXd supply_temperature_k;  // Hp
  double objective = 0.0;                // V of eq. 8.56, same units as ComfortMpcResult
  bool optimal = false;                  // Bonmin reports the search finished (proven)
  double solve_time_ms = 0.0;
  double floor_envelope_lo_c = 0.0, floor_envelope_hi_c = 0.0;  // big-M bounds on T_f used
};

// Errors: Unavailable when Bonmin finds no solution within time_limit_s, Internal when it
// throws.
StatusOr<ComfortBonminResult> SolveComfortWithBonmin(const ComfortMpc& mpc,
                                                     const ComfortMpcInputs& in,
                                                     double time_limit_s);

}  // namespace heatmpc
