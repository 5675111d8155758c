#pragma once
// The thesis's single-zone model of the whole house (chapter 4, eqs. 4.1-4.3, 4.8):
//   C_f dT_f/dt = -U_f T_f + U_f T_r + P_h
//   C_r dT_r/dt = -(U_f + U_a) T_r + U_f T_f + U_a T_a + s I_s
// x = [T_f; T_r] (K), u = P_h (W), d = [I_s; T_a]; discretised by zero-order hold.
//
// Thread-safety: immutable after Create(); share freely.

#include <Eigen/Dense>

#include "core/common/status.h"
#include "core/house/house.h"
#include "core/model/multizone_model.h"

namespace heatmpc {

class SingleZoneModel {
 public:
  static StatusOr<SingleZoneModel> Create(const SingleZoneConfig& config, double sample_time_s);

  double sample_time_s() const { return sample_time_s_; }
  const Eigen::Matrix2d& a() const { return a_; }      // continuous, 1/s
  const Eigen::Vector2d& b() const { return b_; }      // continuous, K/J
  const Eigen::Matrix2d& e() const { return e_; }      // continuous
  const Eigen::Matrix2d& a_d() const { return a_d_; }  // discrete (eq. 4.8)
  const Eigen::Vector2d& b_d() const { return b_d_; }  // K per W held one step
  const Eigen::Matrix2d& e_d() const { return e_d_; }
  const Eigen::Vector2d& g_d() const { return g_d_; }   // K per W into the air, held one step
  static Eigen::RowVector2d c() { return {0.0, 1.0}; }  // y = T_r

  Eigen::Vector2d Step(const Eigen::Vector2d& x, double heat_power_w, const Disturbance& d) const {
    return a_d_ * x + b_d_ * heat_power_w + e_d_ * d.AsVector();
  }

 private:
  double sample_time_s_ = 0.0;
  Eigen::Matrix2d a_, e_, a_d_, e_d_;
  Eigen::Vector2d b_, b_d_, g_d_;
};

}  // namespace heatmpc
