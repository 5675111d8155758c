#pragma once
// Independent reference for the comfort MPC: every valve vector v in {0,1}^N is tried and
// each fixed-valve problem is solved by Ipopt in the thesis's full-space form, built here
// from the model matrices and not from ComfortMpc's condensed QP:
//   variables  T_out,l (l = 0..Hp-1), x_l (l = 1..Hp), floor slacks s_i, terminal slacks
//              gamma (N + 1, eq. 8.59, with -gamma <= y_Hp - r_Hp <= gamma),
//   equalities x_{l+1} = A_d x_l + E_d d_l + B_d P_l  (eq. 8.25 with z = v T exactly),
//   inequalities P_h,l >= 0 (the heat pump cannot cool; not in the thesis), eq. 8.59, the
//              softened floor band of eq. 8.32,
//   cost       eq. 8.56 with gamma^T S gamma kept explicit.
// Slow by design (one Ipopt solve of about 130 variables per valve vector: minutes for 11
// rooms); used by tests and "bench comfort --verify".
//
// Thread-safety: Ipopt calls are serialised by IpoptProcessMutex().

#include <vector>

#include "core/common/status.h"
#include "core/control/comfort_mpc.h"

namespace heatmpc {

struct ComfortReferenceResult {
  std::vector<bool> valves_open;  // the best valve vector
  Eigen::VectorXd supply_temperature_k;
  double objective = 0.0;                   // V at the best valve vector
  std::vector<double> objective_by_valves;  // V for valve vector number b (bit i = room i)
};

// Ipopt's optimum for one valve vector.
StatusOr<double> SolveComfortValvesWithIpopt(const ComfortMpc& mpc, const ComfortMpcInputs& in,
                                             const std::vector<bool>& valves_open,
                                             Eigen::VectorXd* supply_temperature_k = nullptr);

// Exhaustive enumeration of all 2^N valve vectors (N <= 20).
StatusOr<ComfortReferenceResult> SolveComfortByIpoptEnumeration(const ComfortMpc& mpc,
                                                                const ComfortMpcInputs& in);

}  // namespace heatmpc
