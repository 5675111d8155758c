#pragma once
// The per-room upper layer (docs/per-room-plan.md; not in the thesis, which plans the
// area-weighted mean room on the single-zone model, eq. 4.10 and chapter 9): every hour, a
// plan over the flex horizon on the multi-zone model (eqs. 3.8-3.23, discretised at the
// flex layer's step) with each room's floor heat as its own continuous input. The heat
// pump's on/off, minimum output, curve, electric range and grid limits, the switching rules
// and the electricity balance are the flex MPC's (eqs. 9.3, 9.23-9.30; FlexProblem builds
// them), and the comfort of every room is an exact soft bound:
//
//   minimise  sum_j  price_j P_grid,j dt + start_cost s_j
//           + sum_i  [ w_below d_ij + w_cold c_ij + w_warm h_ij ] dt
//   s.t.  x_{j+1} = A_d x_j + B_d P_j + E_d d_j + G_d (w + g_j)      (eq. 3.23, P_j in W)
//         0 <= P_ij <= c qbar_i b_i (T_out,max - T_f,ij)              (eq. 3.17, valve open)
//         P_h,min delta_j <= sum_i P_ij <= PWL_k(delta_j, P_e,j)       (eq. 4.18, chords)
//         P_e,min delta_j <= P_e,j <= P_e,max,j delta_j,  P_grid,j >= P_e,j - P_pv,j, >= 0
//         d_ij >= r_ij - T_r,ij+1,  c_ij >= r_ij - band_cold - T_r,ij+1,
//         h_ij >= T_r,ij+1 - r_ij - band_warm,   d, c, h >= 0
//         minimum on/off times (eqs. 9.24-9.25), s_j >= delta_j - delta_j-1, locks and caps.
//
// The heat-pump curve P_h(P_e) is concave (c2 < 0), so its chords' lower envelope (the
// piecewise-linear interpolant at `curve_segments` points) lies below it: every plan is
// feasible for the true curve, and the electricity reported is the least the true curve
// needs for the planned heat (eq. 4.22). A room below reference - band_cold costs w_cold
// per K and hour on top of w_below, more than any heat a room can use in an hour.
//
// The minimum on/off times are in the start/stop form of Rajan and Takriti, whose
// relaxation is the convex hull of the allowed schedules. Solver: our branch and bound over
// Clp (core/solvers/milp.h) over the on/off values; kOptimal means proven within
// flex_mpc.optimality_gap_dkk.
//
// Thread-safety: immutable after Create(); Solve() is const and may run concurrently (the
// MILP solves are serialised by SolveMilp).

#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/common/status.h"
#include "core/control/flex_mpc_types.h"
#include "core/house/house.h"
#include "core/model/multizone_model.h"
#include "core/model/single_zone_model.h"
#include "core/solvers/milp.h"

namespace heatmpc {

struct RoomPlanInput {
  // Prices, PV, weather, the supply temperature for COP, the switching history, decided
  // steps and grid limits, as for the flex MPC (its state_k, reference_k and heat fields are
  // checked but the per-room fields below are what this plan uses).
  FlexMpcInput flex;
  Eigen::VectorXd multizone_state_k;  // x_0 = [T_f; T_r], 2N, K (the EKF mean)
  Eigen::MatrixXd room_reference_k;   // r_ij, N x H, K: in force at the end of step j
  Eigen::VectorXd room_heat_w;        // the EKF's heat disturbance per room, W (empty: 0)
  Eigen::MatrixXd room_gains_w;       // known heat into each room per step, N x H (empty: 0)
};

struct RoomPlanResult {
  FlexMpcResult plan;                   // per step: on/off, total heat, electricity, means
  Eigen::MatrixXd room_heat_w;          // P_ij, N x H, W
  Eigen::MatrixXd room_temperature_k;   // T_r at the end of each step, N x H
  Eigen::MatrixXd floor_temperature_k;  // T_f at the end of each step, N x H
  double comfort_cost_dkk = 0.0;        // the w_below, w_cold and w_warm terms
  double cold_k_h = 0.0;                // sum of c_ij dt: planned K h below the cold bound
};

class RoomPlanMpc {
 public:
  // Builds the multi-zone model at flex_mpc.sample_time_s. Errors: the house is invalid.
  static StatusOr<RoomPlanMpc> Create(const HouseConfig& house);

  // Errors: kInvalidArgument naming the field when an input has the wrong size or is not
  // finite; kFailedPrecondition when the solver found no plan in its time (the caller falls
  // back to the single-zone plan).
  StatusOr<RoomPlanResult> Solve(const RoomPlanInput& input,
                                 const FlexMpcSolveOptions& options = {}) const;

  // The MILP Solve solves, and where its columns are, for checks (the Ipopt enumeration
  // reference fixes the on/off columns and solves the remaining LP).
  struct Built {
    MilpProblem milp;
    std::vector<int> on_column;  // delta_j, H entries
    // Whether an on/off schedule (H entries, 0 or 1) meets the switching rules with the
    // input's history (the automaton of the flex MPC; the MILP has them as rows).
    std::function<bool(const std::vector<int8_t>&)> schedule_allowed;
  };
  StatusOr<Built> Build(const RoomPlanInput& input) const;

  const HouseConfig& house() const { return house_; }
  const MultiZoneModel& model() const { return model_; }

 private:
  RoomPlanMpc(HouseConfig house, MultiZoneModel model, SingleZoneModel single_zone)
      : house_(std::move(house)), model_(std::move(model)), single_zone_(std::move(single_zone)) {}
  struct Layout;
  StatusOr<Built> BuildWithLayout(const RoomPlanInput& input, Layout* layout) const;
  HouseConfig house_;
  MultiZoneModel model_;
  SingleZoneModel single_zone_;
};

}  // namespace heatmpc
