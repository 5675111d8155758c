#pragma once
// The least-squares problem behind Identify (identification.h): parameter vector, the
// simulation residuals of eq. 3.39 and a bounded Levenberg-Marquardt. Private to
// core/identification.

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/identification/identification.h"

namespace heatmpc::identification_internal {

// One entry of theta. Room and wall parameters are theta = ln(value / prior value);
// initial floor temperatures are theta = T_f(0) - guess, K.
struct FreeParameter {
  enum class Kind { kRoom, kWall, kFloorInitial };
  Kind kind = Kind::kRoom;
  int index = 0;  // room or wall
  int field = 0;  // for rooms: 0 C_f, 1 C_r, 2 s, 3 U_f, 4 U_a, 5 b
  double prior_value = 0.0;
  double lower = 0.0, upper = 0.0;  // bounds on theta
  double prior_std = 0.0;           // of theta
  std::string path;                 // house-file JSON pointer (empty for floor initials)
};

class GreyBoxProblem {
 public:
  GreyBoxProblem(const HouseConfig& prior, const IdentificationData& data, int fit_end,
                 const IdentificationOptions& options);

  const std::vector<FreeParameter>& parameters() const { return parameters_; }
  int parameter_count() const { return static_cast<int>(parameters_.size()); }
  // Data residuals (simulated - measured) / measurement_std_k, then the prior residuals.
  int residual_count() const { return data_residuals_ + parameter_count(); }
  int data_residuals() const { return data_residuals_; }
  int measured_count() const { return measured_count_; }

  // The house and initial floor temperatures theta stands for.
  HouseConfig HouseFor(const Eigen::VectorXd& theta) const;
  Eigen::VectorXd FloorInitialK(const Eigen::VectorXd& theta) const;
  // False when the model rejects the house theta stands for.
  bool Residuals(const Eigen::VectorXd& theta, Eigen::VectorXd* r) const;

 private:
  const HouseConfig& prior_;
  const IdentificationData& data_;
  int fit_end_ = 0;
  double measurement_std_k_ = 0.0;
  int n_ = 0;
  int data_residuals_ = 0;
  int measured_count_ = 0;
  std::vector<FreeParameter> parameters_;
  Eigen::VectorXd room_initial_k_, floor_guess_k_;
};

struct LmResult {
  Eigen::VectorXd theta;
  int iterations = 0;
  int evaluations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  bool converged = false;
  Eigen::MatrixXd jacobian;  // at theta, free columns only
};

// Bounded Levenberg-Marquardt (Marquardt's diagonal scaling, steps projected onto the
// bounds) over the parameters with free[j] true, from theta0.
LmResult LevenbergMarquardt(const GreyBoxProblem& problem, const Eigen::VectorXd& theta0,
                            const std::vector<bool>& free, int max_iterations,
                            double relative_tolerance);

}  // namespace heatmpc::identification_internal
