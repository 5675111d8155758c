#include "core/estimation/single_zone_kf.h"

#include <cmath>

#include "core/common/units.h"
#include "core/estimation/kalman_update.h"

namespace heatmpc {

double HeatPowerFromWaterW(double specific_heat_j_per_kg_k, double total_flow_kg_per_s,
                           double supply_temperature_k, double return_temperature_k) {
  return specific_heat_j_per_kg_k * total_flow_kg_per_s *
         (supply_temperature_k - return_temperature_k);
}

std::optional<double> AreaWeightedMeanK(const Eigen::VectorXd& temperature_k,
                                        const std::vector<bool>& present,
                                        const Eigen::VectorXd& area_weights) {
  if (temperature_k.size() != area_weights.size() ||
      static_cast<Eigen::Index>(present.size()) != area_weights.size()) {
    return std::nullopt;
  }
  double weighted = 0.0, weight = 0.0;
  for (Eigen::Index i = 0; i < area_weights.size(); ++i) {
    if (!present[i]) continue;
    if (!std::isfinite(temperature_k(i))) return std::nullopt;
    weighted += area_weights(i) * temperature_k(i);
    weight += area_weights(i);
  }
  if (weight <= 0.0) return std::nullopt;
  return weighted / weight;
}

StatusOr<SingleZoneKf> SingleZoneKf::Create(const HouseConfig& house) {
  if (std::vector<HouseProblem> problems = ValidateHouse(house); !problems.empty()) {
    return InvalidArgument("invalid house: " + DescribeHouseProblems(problems));
  }
  StatusOr<SingleZoneModel> model =
      SingleZoneModel::Create(house.single_zone, house.kf.sample_time_s);
  if (!model.ok()) return model.status();
  return SingleZoneKf(std::move(model).value(), house.kf);
}

EstimatorState SingleZoneKf::InitialState(int64_t time_s) const {
  EstimatorState state;
  state.mean = Eigen::VectorXd::Constant(2, KelvinFromCelsius(config_.initial_temperature_c));
  state.covariance = config_.initial_variance_k2 * Eigen::MatrixXd::Identity(2, 2);
  state.time_s = time_s;
  return state;
}

Status SingleZoneKf::Correct(double y_k, EstimatorState* state, double* innovation_k) const {
  if (state->mean.size() != 2 || state->covariance.rows() != 2 || state->covariance.cols() != 2) {
    return InvalidArgument("estimator state has the wrong size for the single-zone model");
  }
  if (!std::isfinite(y_k)) return InvalidArgument("mean room temperature is not finite");
  if (state->corrected) {
    return FailedPrecondition("estimate already corrected at this time; predict first");
  }
  const Eigen::MatrixXd c = SingleZoneModel::c();
  const Eigen::MatrixXd r = Eigen::MatrixXd::Constant(1, 1, config_.measurement_variance_k2);
  const Eigen::VectorXd residual = KalmanMeasurementUpdate(
      c, r, Eigen::VectorXd::Constant(1, y_k), &state->mean, &state->covariance, nullptr);
  state->corrected = true;
  if (innovation_k != nullptr) *innovation_k = residual(0);
  return Status::Ok();
}

Status SingleZoneKf::Predict(double heat_power_w, const Disturbance& d,
                             EstimatorState* state) const {
  if (state->mean.size() != 2 || state->covariance.rows() != 2 || state->covariance.cols() != 2) {
    return InvalidArgument("estimator state has the wrong size for the single-zone model");
  }
  if (!std::isfinite(heat_power_w) || !std::isfinite(d.solar_intensity) ||
      !std::isfinite(d.ambient_temperature_k)) {
    return InvalidArgument("inputs and disturbances must be finite");
  }
  state->mean = model_.Step(state->mean, heat_power_w, d);
  Eigen::Vector2d q(config_.floor_process_variance_k2, config_.room_process_variance_k2);
  KalmanCovariancePredict(model_.a_d(), q.asDiagonal().toDenseMatrix(), &state->covariance);
  state->time_s += static_cast<int64_t>(std::llround(model_.sample_time_s()));
  state->corrected = false;
  return Status::Ok();
}

}  // namespace heatmpc
