#pragma once
// The thesis's lumped-parameter multi-zone model (chapter 3), built from a house file for
// any number of rooms and inner walls.
//
// Continuous RC network (eqs. 3.8-3.15):   M xdot = A_rc x + B_rc u_rc + E_rc d
//   x    = [T_f(room 1..N); T_r(room 1..N)]   (2N, kelvin)
//   u_rc = [P_1..P_N]                          (N, W of heat into each floor slab)
//   d    = [I_s; T_a]                          (solar intensity in [0,1], ambient K)
// Discretised by zero-order hold at sample_time_s (eq. 3.23):
//   x+ = A_d x + B_d u_rc + E_d d
// Heat inflow per circuit (eq. 3.17): P_i = c q_i b_i (T_out - T_f,i), with q_i = q-bar_i v_i
// (eq. 3.3). Substituting gives the nonlinear step f(x, u, d) of eq. 3.26 with
// u = [q_1..q_N; T_out]. Heat drawn from the heat pump (eq. 3.34):
//   P_h = c q_tot T_out - c sum_i q_i a_i T_f,i.
//
// Thread-safety: immutable after Create(); share freely.

#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/house/house.h"

namespace heatmpc {

// Disturbance d = [I_s; T_a] (eq. 3.10).
struct Disturbance {
  double solar_intensity = 0.0;        // I_s, dimensionless, G / 1000 W/m2 (docs/model-notes.md)
  double ambient_temperature_k = 0.0;  // T_a
  Eigen::Vector2d AsVector() const { return {solar_intensity, ambient_temperature_k}; }
};

// Input u = [q; T_out] (eq. 3.19).
struct MultiZoneInput {
  Eigen::VectorXd flow_kg_per_s;      // q_i, N entries, each in [0, q-bar_i]
  double supply_temperature_k = 0.0;  // T_out
};

class MultiZoneModel {
 public:
  // Validates the house and builds continuous and discrete matrices.
  static StatusOr<MultiZoneModel> Create(const HouseConfig& house, double sample_time_s);

  int room_count() const { return room_count_; }
  int state_count() const { return 2 * room_count_; }
  double sample_time_s() const { return sample_time_s_; }
  const std::vector<std::string>& room_ids() const { return room_ids_; }
  double water_specific_heat_j_per_kg_k() const { return specific_heat_; }

  // Continuous-time matrices of eq. 3.9 and eq. 3.21.
  const Eigen::VectorXd& capacities_j_per_k() const { return capacities_; }  // diag(M)
  const Eigen::MatrixXd& a_rc() const { return a_rc_; }                      // 2N x 2N, W/K
  const Eigen::MatrixXd& e_rc() const { return e_rc_; }                      // 2N x 2, [W, W/K]
  const Eigen::MatrixXd& a() const { return a_; }                            // M^-1 A_rc, 1/s
  const Eigen::MatrixXd& b() const { return b_; }                            // M^-1 B_rc, K/J
  const Eigen::MatrixXd& e() const { return e_; }                            // M^-1 E_rc

  // Discrete-time matrices of eq. 3.22/3.23 and the output matrix of eq. 3.27.
  const Eigen::MatrixXd& a_d() const { return a_d_; }  // 2N x 2N
  const Eigen::MatrixXd& b_d() const { return b_d_; }  // 2N x N, K per W held one step
  const Eigen::MatrixXd& e_d() const { return e_d_; }  // 2N x 2
  Eigen::MatrixXd c_d() const;                         // N x 2N, picks T_r
  // Heat into the room air nodes held over one step, K per W (2N x N): the input matrix of
  // the per-room heat disturbance w in x+ = f(x, u, d) + G_d w (offset-free estimation).
  const Eigen::MatrixXd& g_d() const { return g_d_; }

  // Per-room parameters in state order.
  const Eigen::VectorXd& nominal_flow_kg_per_s() const { return nominal_flow_; }
  const Eigen::VectorXd& floor_bias() const { return floor_bias_; }
  const Eigen::VectorXd& return_factor() const { return return_factor_; }
  // Area weights S_i / sum S (eq. 4.10); sum to one.
  const Eigen::VectorXd& area_weights() const { return area_weights_; }

  // The learnt daily internal gains (RoomConfig::daily_gains_w), W into each room's air
  // over the hour that holds time_s; zeros when the house has none. They enter like the
  // heat disturbance: x+ = f(x, u, d) + G_d (gains + w).
  bool has_daily_gains() const { return daily_gains_w_.size() > 0; }
  Eigen::VectorXd DailyGainsW(int64_t time_s) const;

  // q = q-bar .* v (eq. 3.3).
  Eigen::VectorXd FlowsForValves(const std::vector<bool>& valves_open) const;

  // P_i = c q_i b_i (T_out - T_f,i) (eq. 3.17), W.
  Eigen::VectorXd HeatInflowsW(const Eigen::VectorXd& x, const MultiZoneInput& u) const;
  // x_{k+1} = f(x_k, u_k, d_k) (eq. 3.26).
  Eigen::VectorXd Step(const Eigen::VectorXd& x, const MultiZoneInput& u,
                       const Disturbance& d) const;
  // df/dx^T (eq. 6.8); depends on u only: A_d - B_d diag(c b_i q_i) [I 0].
  Eigen::MatrixXd StateJacobian(const MultiZoneInput& u) const;
  // Continuous-time derivative with P held at the given value (eq. 3.20).
  Eigen::VectorXd Derivative(const Eigen::VectorXd& x, const Eigen::VectorXd& heat_inflows_w,
                             const Disturbance& d) const;
  // P_h = c q_tot T_out - c sum q_i a_i T_f,i (eq. 3.34), W.
  double HeatConsumptionW(const Eigen::VectorXd& x, const MultiZoneInput& u) const;
  // Area-weighted mean of the room temperatures (eq. 4.10), K.
  double MeanRoomTemperatureK(const Eigen::VectorXd& x) const;
  // Area-weighted mean of the floor temperatures, K.
  double MeanFloorTemperatureK(const Eigen::VectorXd& x) const;

 private:
  MultiZoneModel() = default;

  int room_count_ = 0;
  double sample_time_s_ = 0.0;
  double specific_heat_ = 0.0;
  std::vector<std::string> room_ids_;
  Eigen::VectorXd capacities_, nominal_flow_, floor_bias_, return_factor_, area_weights_;
  Eigen::MatrixXd a_rc_, e_rc_, a_, b_, e_, a_d_, b_d_, e_d_, g_d_;
  Eigen::MatrixXd daily_gains_w_;  // N x 24, or empty
};

}  // namespace heatmpc
