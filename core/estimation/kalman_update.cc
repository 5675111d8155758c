#include "core/estimation/kalman_update.h"

namespace heatmpc {

Eigen::VectorXd KalmanMeasurementUpdate(const Eigen::MatrixXd& c, const Eigen::MatrixXd& r,
                                        const Eigen::VectorXd& y, Eigen::VectorXd* mean,
                                        Eigen::MatrixXd* covariance,
                                        Eigen::MatrixXd* innovation_covariance) {
  const Eigen::MatrixXd& p = *covariance;
  const Eigen::VectorXd residual = y - c * *mean;
  const Eigen::MatrixXd pct = p * c.transpose();
  Eigen::MatrixXd s = c * pct + r;
  s = 0.5 * (s + s.transpose());
  // K = P C^T S^-1, via a Cholesky solve of S K^T = C P.
  const Eigen::MatrixXd gain = s.llt().solve(pct.transpose()).transpose();
  *mean += gain * residual;
  const Eigen::MatrixXd i_kc = Eigen::MatrixXd::Identity(p.rows(), p.cols()) - gain * c;
  Eigen::MatrixXd updated = i_kc * p * i_kc.transpose() + gain * r * gain.transpose();
  *covariance = 0.5 * (updated + updated.transpose());
  if (innovation_covariance != nullptr) *innovation_covariance = std::move(s);
  return residual;
}

void KalmanCovariancePredict(const Eigen::MatrixXd& a, const Eigen::MatrixXd& q,
                             Eigen::MatrixXd* covariance) {
  Eigen::MatrixXd predicted = a * *covariance * a.transpose() + q;
  *covariance = 0.5 * (predicted + predicted.transpose());
}

}  // namespace heatmpc
