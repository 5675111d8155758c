#pragma once
// The return factors a_i of the heat-consumption model (thesis section 3.6.6, eqs.
// 3.48-3.51), fitted by linear least squares on EKF floor estimates. Private to
// core/identification.

#include <Eigen/Dense>
#include <vector>

#include "core/identification/identification.h"

namespace heatmpc::identification_internal {

// x_{k|k} ([T_f; T_r], 2N) at every sample, from an EKF of the house's model with the
// validation tuning.
StatusOr<std::vector<Eigen::VectorXd>> FilteredTemperatures(const HouseConfig& house,
                                                            const IdentificationData& data,
                                                            const PredictionOptions& options);

struct ReturnFactorFit {
  Eigen::VectorXd return_factor;  // a_i, N
  Eigen::VectorXd std_error;      // N, NaN when not determined
  int samples = 0;                // heated samples with measured heat used
};

// Least squares on eq. 3.49 over samples [0, end) that heated and measured the heat:
//   c sum_i q_i a_i T_f,i = c q_tot T_out - P_h       (eq. 3.34 solved for the unknowns)
// each row divided by heat_std_w, plus the prior rows (a_i - a_i,prior) / prior_std. A room
// whose valve never opened keeps its prior value. a is clamped to the house file's
// [0.5, 1.5].
ReturnFactorFit FitReturnFactors(const HouseConfig& house, const IdentificationData& data,
                                 const std::vector<Eigen::VectorXd>& filtered, int end,
                                 double heat_std_w, double prior_std);

// RMS of the measured heat against eq. 3.34 over heated samples [from, end), W; NaN if none.
double HeatRmsW(const HouseConfig& house, const IdentificationData& data,
                const std::vector<Eigen::VectorXd>& filtered, int from, int end, int* count);

}  // namespace heatmpc::identification_internal
