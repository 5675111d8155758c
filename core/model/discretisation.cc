#include "core/model/discretisation.h"

#include <unsupported/Eigen/MatrixFunctions>

namespace heatmpc {

DiscreteLinearSystem DiscretiseZeroOrderHold(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                             double sample_time_s) {
  const Eigen::Index n = a.rows();
  const Eigen::Index m = b.cols();
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + m, n + m);
  augmented.topLeftCorner(n, n) = a * sample_time_s;
  augmented.topRightCorner(n, m) = b * sample_time_s;
  const Eigen::MatrixXd exponential = augmented.exp();
  return {exponential.topLeftCorner(n, n), exponential.topRightCorner(n, m)};
}

}  // namespace heatmpc
