#pragma once
// The comfort MPC (thesis chapter 8): every 15 minutes choose which floor-heating valves are
// open (constant over the horizon, eq. 8.55) and the supply temperature for each of the
// H_p steps, tracking the room references and the flex plan's heat budget.
//
// The problem (docs/comfort-mpc.md has the derivation). With v in {0,1}^N and T_out,l
// for l = 0..H_p-1 held over quarter l (zero-order hold), the MLD model (eqs. 8.19-8.30)
// with z = [T_f v; T_out v] taken as the exact products it encodes gives
//   x_{l+1} = A_d x_l + E_d d_l + B_d P_l,  P_l,i = c qbar_i b_i v_i (T_out,l - T_f,l,i)
//   P_h,l   = c sum_i qbar_i v_i (T_out,l - a_i T_f,l,i)                  (eq. 8.27, 3.34)
// and the cost (eq. 8.56, Bryson weights eq. 8.52, P_h weight x heat_weight_factor from
// section 10.2, gamma eliminated because gamma = |e| at the optimum of eq. 8.59):
//   V = sum_{l=1..Hp} sum_i (T_r,l,i - r_i)^2 / sr^2
//     + sum_{l=0..Hp-1} f (P_h,l - B_l)^2 / sp^2 + sum_l T_out,l^2 / sT^2
//     + S [ sum_i (T_r,Hp,i - r_i)^2 / sr^2 + (P_h,Hp-1 - B_Hp-1)^2 / sp^2 ]
//     + sum_i (wl s_i + wq s_i^2)
//   s.t. T_out,min <= T_out,l <= T_out,max,
//        T_f,min - eps - s_i <= T_f,l,i <= T_f,max + eps + s_i  (l = 1..Hp, all i; eq. 8.32)
//        P_h,l >= 0  (l = 0..Hp-1; not in the thesis: the heat pump cannot cool, see
//                     docs/comfort-mpc.md)
// The floor bounds are softened by s_i >= 0 (see ComfortMpcConfig) so that any input has a
// solution; which were violated is reported.
//
// Solver: for fixed v the problem is a convex QP in (T_out, s), solved exactly by
// SolveDenseQp, first without the floor rows (4 variables; optimal for the full QP when the
// floors stay in their band) and with them only otherwise. The valve vectors are searched
// by depth-first branch and bound whose node bound is a valid lower bound from interval
// arithmetic (ComfortSolveContext::LowerBound in comfort_mpc.cc), so the result is the
// global optimum whenever the outcome is kOptimal.
//
// Thread-safety: immutable after Create(); Solve() may run concurrently on one object.

#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/estimation/estimator_state.h"
#include "core/house/house.h"
#include "core/model/multizone_model.h"
#include "core/signals/signals.h"

namespace heatmpc {

// Everything one solve depends on besides the house.
struct ComfortMpcInputs {
  Eigen::VectorXd state_k;            // x_0 = [T_f; T_r], 2N, K (the EKF mean)
  std::vector<Disturbance> forecast;  // d_l for l = 0..Hp-1 (I_s, T_a per quarter)
  Eigen::VectorXd room_reference_k;   // r_i, N, K (constant over the horizon, sec. 10.1)
  Eigen::VectorXd heat_budget_w;      // B_l = flex plan's P_h for quarter l, Hp, W
  // Heat into each room's air besides the modelled gains, W, held over the horizon: the
  // EKF's disturbance estimate (offset-free MPC). Empty: none.
  Eigen::VectorXd room_heat_w;
  // Known heat into each room's air per step besides that, N x Hp, W: the house's learnt
  // daily gains (RoomConfig::daily_gains_w) over each step. Empty: none.
  Eigen::MatrixXd room_heat_per_step_w;
  // The least heat the heat pump gives while its compressor runs, W (P_h at P_e,min, eq.
  // 4.18-4.19): every quarter's tracked heat P_h,l must reach it (hard), so the valves chosen
  // can take the pump's minimum output instead of stopping it at low load. 0: no minimum.
  double min_heat_w = 0.0;
  // Lower bound of the first supply temperature T_out,0, K: the water is already at T_s and
  // a compressor stops when the supply runs more than its hysteresis above the command, so
  // the command may drop only that fast (ControlLoop: T_s - max_supply_drop_k). 0: none.
  double min_first_supply_k = 0.0;
  // The supplies the heat pump's actuation profile can deliver now (core/control/
  // actuation.h, AllowedSupply), K: every T_out,l lies in [supply_lower_k, supply_upper_k]
  // intersected with the pump's range. 0 and 0 (supply_setpoint): the pump's range.
  double supply_lower_k = 0.0;
  double supply_upper_k = 0.0;
  // Sorted; not empty: T_out,0, the supply applied now, must be one of these (the offset
  // grid, the SG-Ready states, the curve alone). Solve first chooses the valves with T_out,0
  // free in the range above, then, for those valves, the choice whose fixed-T_out,0 QP is
  // best; that QP's value is convex in T_out,0, so only the two choices around the free
  // optimum are tried (more only when neither is feasible). Members below
  // min_first_supply_k are left out (all below: the highest is taken).
  std::vector<double> first_supply_choices_k;
  // A schedule's references for the state at the end of each step, N x Hp, K; empty (the
  // thesis's case): room_reference_k at every step.
  Eigen::MatrixXd room_reference_per_step_k;
  // Valves fixed at a state, one per room (-1 free, 0 closed, 1 open): a valve that does
  // not follow its command is planned as it is (core/control/following.h). Empty: all free.
  std::vector<int8_t> valve_fixed;
  double RoomReferenceK(int room, int step) const {
    return room_reference_per_step_k.size() == 0 ? room_reference_k(room)
                                                 : room_reference_per_step_k(room, step);
  }
};

struct ComfortMpcOptions {
  // Wall-clock budget, ms; <= 0 uses the house's comfort_mpc.time_budget_ms. Past it the
  // best solution found so far is returned with outcome kBudgetReached.
  double time_budget_ms = 0.0;
  // Stop after this many branch-and-bound nodes (0 = no limit); the result is then not
  // proven optimal. Makes "budget exhausted" testable without clocks.
  int64_t max_nodes = 0;
  // Turn off bounding: solve the QP of every valve vector (for checks and the bench).
  bool exhaustive = false;
};

// Cost terms of eq. 8.56 (dimensionless, as V above); total is their sum.
struct ComfortCostTerms {
  double room_tracking = 0.0;    // stage room errors, l = 1..Hp
  double heat_tracking = 0.0;    // stage P_h errors, l = 0..Hp-1, weight x heat_weight_factor
  double supply_penalty = 0.0;   // R T_out^2
  double terminal_slack = 0.0;   // gamma^T S gamma (eq. 8.59)
  double floor_violation = 0.0;  // softened floor bounds
  double total = 0.0;
};

// A soft constraint that could not be met.
struct SoftConstraintViolation {
  std::string constraint;  // "floor_max" or "floor_min"
  int room = 0;            // index in house order
  int step = 0;            // l, 1..Hp, of the largest violation
  double amount_k = 0.0;   // how far outside [T_f,min - eps, T_f,max + eps]
};

struct ComfortMpcResult {
  std::vector<bool> valves_open;                  // N, constant over the horizon
  Eigen::VectorXd supply_temperature_k;           // T_out,l, Hp; apply element 0 now
  Eigen::MatrixXd predicted_room_temperature_k;   // N x Hp, T_r,l for l = 1..Hp
  Eigen::MatrixXd predicted_floor_temperature_k;  // N x Hp, T_f,l for l = 1..Hp
  Eigen::VectorXd heat_power_w;                   // P_h,l for l = 0..Hp-1
  Eigen::VectorXd floor_slack_k;                  // s_i, N
  ComfortCostTerms cost;   // evaluated by simulating the model with the chosen inputs
  double objective = 0.0;  // V as the solver's QP computed it (equals cost.total)
  std::vector<SoftConstraintViolation> violations;
  SolveOutcome outcome = SolveOutcome::kOptimal;
  // No valve set could take min_heat_w; the result is the optimum without that minimum.
  bool min_heat_relaxed = false;
  int64_t nodes = 0;       // branch-and-bound nodes whose bound was evaluated
  int64_t qps_solved = 0;  // fixed-valve QPs solved
  double solve_time_ms = 0.0;

  bool proven_optimal() const { return outcome == SolveOutcome::kOptimal; }
};

// The weights of V above, derived from the house's comfort_mpc section.
struct ComfortWeights {
  double room_per_k2 = 0.0;           // 1 / sr^2
  double heat_per_w2 = 0.0;           // f / sp^2
  double supply_per_k2 = 0.0;         // 1 / sT^2
  double terminal_room_per_k2 = 0.0;  // S / sr^2
  double terminal_heat_per_w2 = 0.0;  // S / sp^2
  double floor_per_k = 0.0;
  double floor_per_k2 = 0.0;
};

class ComfortMpc {
 public:
  static StatusOr<ComfortMpc> Create(const HouseConfig& house);

  // The comfort MPC's decision for x_0 = inputs.state_k (the EKF mean).
  StatusOr<ComfortMpcResult> Solve(const ComfortMpcInputs& inputs,
                                   const ComfortMpcOptions& options = {}) const;
  // The optimum for one fixed valve vector (one QP); the outcome refers to that QP.
  // FailedPrecondition when no supply trajectory keeps P_h >= 0 for these valves. It
  // honours the supply range of the inputs but not first_supply_choices_k (Solve does).
  StatusOr<ComfortMpcResult> SolveForValves(const ComfortMpcInputs& inputs,
                                            const std::vector<bool>& valves_open) const;
  // Evaluates V for given valves and supply temperatures (the floor slacks at their
  // optimal value for them), by simulating the model: an independent check of the QP.
  ComfortMpcResult Evaluate(const ComfortMpcInputs& inputs, const std::vector<bool>& valves_open,
                            const Eigen::VectorXd& supply_temperature_k) const;

  // Checks sizes and finiteness of the inputs: every problem, named by the input's field.
  FieldProblems ValidateInputs(const ComfortMpcInputs& inputs) const;

  // The tracked heat is P_h,l = c sum_i q_i v_i w_i (T_out,l - r_i T_f,l,i) with
  // (w_i, r_i) = (b_i, 1) for kDeliveredToFloors (eq. 3.17) and (1, a_i) for
  // kConsumptionEq334 (eq. 3.34); the reference solvers use the same vectors.
  const Eigen::VectorXd& heat_flow_weight() const { return heat_flow_weight_; }
  const Eigen::VectorXd& heat_return_factor() const { return heat_return_factor_; }
  // P_h for state x and input u under this definition, W.
  double TrackedHeatW(const Eigen::VectorXd& x, const MultiZoneInput& u) const;
  // The part of x_{l+1} that does not depend on x_l or the inputs: E_d d_l + G_d w, K.
  Eigen::VectorXd KnownStepTermK(const ComfortMpcInputs& inputs, int l) const;

  const MultiZoneModel& model() const { return model_; }
  const ComfortMpcConfig& config() const { return config_; }
  const ComfortWeights& weights() const { return weights_; }
  int horizon_steps() const { return config_.horizon_steps; }
  double supply_min_k() const { return supply_min_k_; }
  double supply_max_k() const { return supply_max_k_; }
  // Floor band of eq. 8.32 including eps.
  double floor_min_k() const { return floor_min_k_; }
  double floor_max_k() const { return floor_max_k_; }

 private:
  ComfortMpc(MultiZoneModel model, const HouseConfig& house);

  MultiZoneModel model_;
  ComfortMpcConfig config_;
  ComfortWeights weights_;
  double supply_min_k_ = 0.0, supply_max_k_ = 0.0, floor_min_k_ = 0.0, floor_max_k_ = 0.0;
  Eigen::VectorXd heat_gain_w_per_k_;  // k_i = c qbar_i b_i
  Eigen::VectorXd heat_flow_weight_, heat_return_factor_;
};

}  // namespace heatmpc
