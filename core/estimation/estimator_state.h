#pragma once
// The state of a Kalman filter as a plain value: mean, covariance and the time they refer
// to. Objects (filters) hold configuration; this struct is what is stored and restored,
// so a server restart resumes exactly where it was (STYLE.md, point 4).

#include <Eigen/Dense>
#include <cstdint>
#include <string>

#include "core/common/status.h"

namespace heatmpc {

struct EstimatorState {
  // Mean of the state estimate (K for temperatures).
  Eigen::VectorXd mean;
  // Covariance of the estimate, K^2; symmetric positive definite.
  Eigen::MatrixXd covariance;
  // Time the estimate refers to, seconds since the Unix epoch (UTC).
  int64_t time_s = 0;
  // True once a measurement update has been applied at time_s (mean is x_{k|k});
  // false for a prediction x_{k|k-1}.
  bool corrected = false;

  bool operator==(const EstimatorState& other) const;
};

// Text form that round-trips bit for bit (doubles as C99 hexadecimal floats).
std::string EncodeEstimatorState(const EstimatorState& state);
StatusOr<EstimatorState> DecodeEstimatorState(const std::string& text);

}  // namespace heatmpc
