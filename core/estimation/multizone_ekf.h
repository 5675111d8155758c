#pragma once
// Extended Kalman filter on the multi-zone model (thesis chapter 6, eqs. 6.3-6.8).
//
//   x_{k+1} = f(x_k, u_k, d_k) + w_k,  w ~ N(0, Q)      (eq. 6.3)
//   y_k     = C_d x_k + v_k,           v ~ N(0, R)      (eq. 6.4)
// When the house's ekf section sets heat_disturbance_variance_w2 > 0 the state is augmented
// with one heat disturbance per room, w (W into the room air, a random walk):
//   x_{k+1} = f(x_k, u_k, d_k) + G_d w_k,  w_{k+1} = w_k + n_k
// (offset-free estimation: Pannocchia & Rawlings 2003; Maeder, Borrelli & Morari 2009).
// The pair is detectable whenever every room is measured (test
// MultiZoneEkf.AugmentedPairIsDetectable), so a persistent model error in a room becomes
// its w instead of a standing prediction error, and the MPCs take w as a known input.
// State layout: [T_f (N); T_r (N); w (N, only when augmented)].
// Measurement update (eq. 6.6) with the Joseph-form covariance
//   P_{k|k} = (I - K C) P (I - K C)^T + K R K^T,
// time update (eq. 6.7) with A_k = df/dx^T (eq. 6.8).
//
// Only the rooms present in a measurement are used: C and R are cut down to those rows,
// so a missing sensor means no update for that room. Non-finite values are rejected with
// InvalidArgument before they touch the state; on any error the state is unchanged.
//
// Thread-safety: the filter is immutable; each EstimatorState must be used by one
// thread at a time.

#include <Eigen/Dense>
#include <vector>

#include "core/common/status.h"
#include "core/estimation/estimator_state.h"
#include "core/house/house.h"
#include "core/model/multizone_model.h"

namespace heatmpc {

// Room temperatures measured at one instant; rooms not measured have present[i] = false.
struct RoomTemperatureMeasurement {
  Eigen::VectorXd temperature_k;  // N entries; entries with present[i] = false are ignored
  std::vector<bool> present;      // N entries
};

// What a measurement update saw, for diagnostics and whiteness tests.
struct Innovation {
  std::vector<int> rooms;         // indices of the rooms used
  Eigen::VectorXd residual_k;     // y - C x_{k|k-1}, one per used room
  Eigen::MatrixXd covariance_k2;  // C P C^T + R
};

class MultiZoneEkf {
 public:
  // Builds the model at house.ekf.sample_time_s.
  static StatusOr<MultiZoneEkf> Create(const HouseConfig& house);

  const MultiZoneModel& model() const { return model_; }
  const EstimatorConfig& config() const { return config_; }
  // Disturbance states: N when augmented, else 0; state_count() = 2N + that.
  int disturbance_count() const;
  int state_count() const { return model_.state_count() + disturbance_count(); }
  // The temperatures [T_f; T_r] of a state (the first 2N entries).
  static Eigen::VectorXd Temperatures(const EstimatorState& state, int room_count) {
    return state.mean.head(2 * room_count);
  }
  // The estimated heat disturbance per room, W (zeros when not augmented).
  Eigen::VectorXd HeatDisturbanceW(const EstimatorState& state) const;
  // Extends a state stored without disturbances (2N) to this filter's layout; false when
  // nothing was to be done.
  bool Upgrade(EstimatorState* state) const;

  // x_0 = initial_temperature_c everywhere, P_0 = initial_variance_k2 I (section 6.2).
  EstimatorState InitialState(int64_t time_s) const;

  // Measurement update at state->time_s (eq. 6.6). A measurement with no room present is
  // a no-op. Fails on wrong sizes, non-finite values or a state already corrected.
  Status Correct(const RoomTemperatureMeasurement& measurement, EstimatorState* state,
                 Innovation* innovation = nullptr) const;

  // Time update over one sample (eq. 6.7); advances state->time_s by the sample time.
  Status Predict(const MultiZoneInput& input, const Disturbance& disturbance,
                 EstimatorState* state) const;

 private:
  MultiZoneEkf(MultiZoneModel model, const EstimatorConfig& config);
  Status CheckState(const EstimatorState& state) const;

  MultiZoneModel model_;
  EstimatorConfig config_;
  Eigen::MatrixXd process_covariance_;  // Q, K^2
};

}  // namespace heatmpc
