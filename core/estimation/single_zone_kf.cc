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
  if (FieldProblems problems = ValidateHouse(house); !problems.empty()) {
    return InvalidArgument("invalid house: " + JoinProblems(problems));
  }
  StatusOr<SingleZoneModel> model =
      SingleZoneModel::Create(house.single_zone, house.kf.sample_time_s);
  if (!model.ok()) return model.status();
  SingleZoneKf kf(std::move(model).value(), house.kf);
  if (house.HasDailyGains()) {
    kf.has_daily_gains_ = true;
    for (int h = 0; h < kDailyGainHours; ++h)
      kf.daily_gains_w_.push_back(house.TotalDailyGainW(h * 3600));
  }
  return kf;
}

int SingleZoneKf::state_count() const { return config_.estimates_heat_disturbance() ? 3 : 2; }

EstimatorState SingleZoneKf::InitialState(int64_t time_s) const {
  const int n = state_count();
  EstimatorState state;
  state.mean = Eigen::VectorXd::Zero(n);
  state.mean.head(2).setConstant(KelvinFromCelsius(config_.initial_temperature_c));
  state.covariance = config_.initial_variance_k2 * Eigen::MatrixXd::Identity(n, n);
  if (n == 3) state.covariance(2, 2) = config_.initial_heat_disturbance_variance_w2;
  state.time_s = time_s;
  return state;
}

bool SingleZoneKf::Upgrade(EstimatorState* state) const {
  if (state_count() != 3 || state->mean.size() != 2 || state->covariance.rows() != 2 ||
      state->covariance.cols() != 2) {
    return false;
  }
  state->mean.conservativeResize(3);
  state->mean(2) = 0.0;
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(3, 3);
  p.topLeftCorner(2, 2) = state->covariance;
  p(2, 2) = config_.initial_heat_disturbance_variance_w2;
  state->covariance = std::move(p);
  return true;
}

double SingleZoneKf::HeatDisturbanceW(const EstimatorState& state) const {
  return state_count() == 3 && state.mean.size() == 3 ? state.mean(2) : 0.0;
}

Status SingleZoneKf::CheckState(const EstimatorState& state) const {
  const int n = state_count();
  if (state.mean.size() != n || state.covariance.rows() != n || state.covariance.cols() != n) {
    return InvalidArgument("estimator state has the wrong size for the single-zone model");
  }
  return Status::Ok();
}

Status SingleZoneKf::Correct(double y_k, EstimatorState* state, double* innovation_k) const {
  if (Status s = CheckState(*state); !s.ok()) return s;
  if (!std::isfinite(y_k)) return InvalidArgument("mean room temperature is not finite");
  if (state->corrected) {
    return FailedPrecondition("estimate already corrected at this time; predict first");
  }
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(1, state_count());
  c.leftCols(2) = SingleZoneModel::c();
  const Eigen::MatrixXd r = Eigen::MatrixXd::Constant(1, 1, config_.measurement_variance_k2);
  const Eigen::VectorXd residual = KalmanMeasurementUpdate(
      c, r, Eigen::VectorXd::Constant(1, y_k), &state->mean, &state->covariance, nullptr);
  state->corrected = true;
  if (innovation_k != nullptr) *innovation_k = residual(0);
  return Status::Ok();
}

Status SingleZoneKf::Predict(double heat_power_w, const Disturbance& d,
                             EstimatorState* state) const {
  if (Status s = CheckState(*state); !s.ok()) return s;
  if (!std::isfinite(heat_power_w) || !std::isfinite(d.solar_intensity) ||
      !std::isfinite(d.ambient_temperature_k)) {
    return InvalidArgument("inputs and disturbances must be finite");
  }
  // Augmented: [x; w]+ = [A_d x + B_d P_h + E_d d + G_d w; w] (see MultiZoneEkf).
  const int n = state_count();
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n);
  a.topLeftCorner(2, 2) = model_.a_d();
  Eigen::Vector2d next = model_.Step(state->mean.head<2>(), heat_power_w, d);
  Eigen::VectorXd q(n);
  q(0) = config_.floor_process_variance_k2;
  q(1) = config_.room_process_variance_k2;
  if (n == 3) {
    a.block(0, 2, 2, 1) = model_.g_d();
    next += model_.g_d() * state->mean(2);
    q(2) = config_.heat_disturbance_variance_w2;
  }
  // The house's learnt daily gains, summed over the rooms, are a known input.
  if (has_daily_gains_) next += model_.g_d() * daily_gains_w_[DailyGainHour(state->time_s)];
  state->mean.head<2>() = next;
  KalmanCovariancePredict(a, q.asDiagonal().toDenseMatrix(), &state->covariance);
  state->time_s += static_cast<int64_t>(std::llround(model_.sample_time_s()));
  state->corrected = false;
  return Status::Ok();
}

}  // namespace heatmpc
