#pragma once
// The least-squares problem behind Identify (identification.h): parameter vector, the
// simulation residuals of eq. 3.39 and a bounded Levenberg-Marquardt. Private to
// core/identification.

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/identification/identification.h"

namespace heatmpc::identification_internal {

// One entry of theta. Room and wall parameters are theta = ln(value / prior value);
// initial floor temperatures are theta = T_f(0) - guess, K; daily gains are
// theta = value - prior value, W (linear: they may change sign).
struct FreeParameter {
  // kSingleZone: a field of the single-zone section (single_zone_fit.h), a log factor too.
  enum class Kind { kRoom, kWall, kFloorInitial, kDailyGain, kSingleZone };
  Kind kind = Kind::kRoom;
  int index = 0;  // room or wall
  int field = 0;  // for rooms: 0 C_f, 1 C_r, 2 s, 3 U_f, 4 U_a, 5 b; for gains: the UTC hour
  double prior_value = 0.0;
  double lower = 0.0, upper = 0.0;  // bounds on theta
  double prior_std = 0.0;           // of theta
  std::string path;                 // house-file JSON pointer (empty for floor initials)
  // The parameter's value for theta_j (the house-file value; for floor initials, K).
  double ValueFor(double theta_j) const {
    return kind == Kind::kDailyGain || kind == Kind::kFloorInitial
               ? prior_value + theta_j
               : prior_value * std::exp(theta_j);
  }
  // Forward-difference step of theta_j: 1e-4 in ln (a 0.01 % change), 1e-3 K for floor
  // temperatures, 1 W for gains (the output is linear in them), well above rounding.
  double DifferenceStep() const {
    return kind == Kind::kFloorInitial ? 1e-3 : kind == Kind::kDailyGain ? 1.0 : 1e-4;
  }
};

// What LevenbergMarquardt needs of a problem: bounded parameters theta, residuals r(theta)
// (data residuals, then one prior residual per parameter), and optionally exact Jacobian
// columns for the daily-gain parameters. The multi-zone (GreyBoxProblem) and the
// single-zone (SingleZoneProblem, single_zone_fit.h) fits share the solver through it.
class LeastSquaresProblem {
 public:
  virtual ~LeastSquaresProblem() = default;
  virtual const std::vector<FreeParameter>& parameters() const = 0;
  int parameter_count() const { return static_cast<int>(parameters().size()); }
  // False when the model rejects the parameters theta stands for.
  virtual bool Residuals(const Eigen::VectorXd& theta, Eigen::VectorXd* r) const = 0;
  // Exact columns for the listed daily-gain parameters; false: use forward differences.
  virtual bool DailyGainJacobian(const Eigen::VectorXd& /*theta*/,
                                 const std::vector<int>& /*gain_parameters*/,
                                 Eigen::MatrixXd* /*columns*/) const {
    return false;
  }
};

class GreyBoxProblem : public LeastSquaresProblem {
 public:
  GreyBoxProblem(const HouseConfig& prior, const IdentificationData& data, int fit_end,
                 const IdentificationOptions& options);

  const std::vector<FreeParameter>& parameters() const override { return parameters_; }
  // Parameters kept at the prior's value because the data cannot determine them, each with
  // the reason ("/rooms/2/floor_capacity_j_per_k: valve open with heat in 3 of 1344 samples").
  const std::vector<std::string>& held() const { return held_; }
  // Data residuals (simulated - measured) / measurement_std_k, then the prior residuals.
  int residual_count() const { return data_residuals_ + parameter_count(); }
  int data_residuals() const { return data_residuals_; }
  int measured_count() const { return measured_count_; }

  // The house and initial floor temperatures theta stands for.
  HouseConfig HouseFor(const Eigen::VectorXd& theta) const;
  Eigen::VectorXd FloorInitialK(const Eigen::VectorXd& theta) const;
  // False when the model rejects the house theta stands for.
  bool Residuals(const Eigen::VectorXd& theta, Eigen::VectorXd* r) const override;
  // The exact Jacobian columns of the residuals for the daily-gain parameters listed (indices
  // into parameters()), one column each: the simulation is affine in the state for given
  // inputs (x+ = A_k x + ... with A_k = df/dx^T, eq. 6.8) and linear in the gains, so their
  // sensitivities S+ = A_k S + G_d E_k follow in one pass instead of one simulation each.
  bool DailyGainJacobian(const Eigen::VectorXd& theta, const std::vector<int>& gain_parameters,
                         Eigen::MatrixXd* columns) const override;

 private:
  const HouseConfig& prior_;
  const IdentificationData& data_;
  int fit_end_ = 0;
  double measurement_std_k_ = 0.0;
  int n_ = 0;
  int data_residuals_ = 0;
  int measured_count_ = 0;
  std::vector<FreeParameter> parameters_;
  std::vector<std::string> held_;
  Eigen::VectorXd room_initial_k_, floor_guess_k_;
};

// Why a fit stopped before convergence or its iteration limit (IdentificationOptions'
// max_wall_s and should_stop).
enum class LmStop { kNone, kBudget, kCancelled };
// Asked between iterations, between damping attempts and every few simulations of the
// Jacobian, so that a stop takes effect within a few simulations (milliseconds).
using LmStopCheck = std::function<LmStop()>;

struct LmResult {
  Eigen::VectorXd theta;  // the best point reached (also when stopped)
  int iterations = 0;
  int evaluations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  bool converged = false;
  LmStop stopped = LmStop::kNone;
  Eigen::MatrixXd jacobian;  // at theta, free columns only; empty when stopped
};

// Bounded Levenberg-Marquardt (Marquardt's diagonal scaling, steps projected onto the
// bounds) over the parameters with free[j] true, from theta0. stop may be empty.
LmResult LevenbergMarquardt(const LeastSquaresProblem& problem, const Eigen::VectorXd& theta0,
                            const std::vector<bool>& free, int max_iterations,
                            double relative_tolerance, const LmStopCheck& stop = {});

// Var(theta_j) of the free columns of jacobian from the Gauss-Newton curvature,
// s2 (J^T J)^-1's diagonal; NaN for all when J^T J is (numerically) singular.
Eigen::VectorXd GaussNewtonVariance(const Eigen::MatrixXd& jacobian, double s2);

}  // namespace heatmpc::identification_internal
