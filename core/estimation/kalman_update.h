#pragma once
// The linear measurement update shared by the EKF and the KF (eqs. 6.6 and 7.7), with
// the Joseph-form covariance, which keeps P symmetric positive semi-definite under
// rounding where the short form (I - K C) P does not.

#include <Eigen/Dense>

namespace heatmpc {

// Updates mean and covariance in place with measurement y = C x + v, v ~ N(0, R).
// Returns the innovation y - C x and writes its covariance S = C P C^T + R.
Eigen::VectorXd KalmanMeasurementUpdate(const Eigen::MatrixXd& c, const Eigen::MatrixXd& r,
                                        const Eigen::VectorXd& y, Eigen::VectorXd* mean,
                                        Eigen::MatrixXd* covariance,
                                        Eigen::MatrixXd* innovation_covariance);

// P = A P A^T + Q, symmetrised against rounding drift.
void KalmanCovariancePredict(const Eigen::MatrixXd& a, const Eigen::MatrixXd& q,
                             Eigen::MatrixXd* covariance);

}  // namespace heatmpc
