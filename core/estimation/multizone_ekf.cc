#include "core/estimation/multizone_ekf.h"

#include <cmath>

#include "core/common/units.h"
#include "core/estimation/kalman_update.h"

namespace heatmpc {

StatusOr<MultiZoneEkf> MultiZoneEkf::Create(const HouseConfig& house) {
  StatusOr<MultiZoneModel> model = MultiZoneModel::Create(house, house.ekf.sample_time_s);
  if (!model.ok()) return model.status();
  return MultiZoneEkf(std::move(model).value(), house.ekf);
}

MultiZoneEkf::MultiZoneEkf(MultiZoneModel model, const EstimatorConfig& config)
    : model_(std::move(model)), config_(config) {
  const int n = model_.room_count();
  Eigen::VectorXd q(state_count());
  q.head(n).setConstant(config_.floor_process_variance_k2);
  q.segment(n, n).setConstant(config_.room_process_variance_k2);
  q.tail(disturbance_count()).setConstant(config_.heat_disturbance_variance_w2);
  process_covariance_ = q.asDiagonal();
}

int MultiZoneEkf::disturbance_count() const {
  return config_.estimates_heat_disturbance() ? model_.room_count() : 0;
}

EstimatorState MultiZoneEkf::InitialState(int64_t time_s) const {
  const int n = model_.state_count(), nd = disturbance_count();
  EstimatorState state;
  state.mean = Eigen::VectorXd::Zero(n + nd);
  state.mean.head(n).setConstant(KelvinFromCelsius(config_.initial_temperature_c));
  Eigen::VectorXd p0(n + nd);
  p0.head(n).setConstant(config_.initial_variance_k2);
  p0.tail(nd).setConstant(config_.initial_heat_disturbance_variance_w2);
  state.covariance = p0.asDiagonal();
  state.time_s = time_s;
  return state;
}

bool MultiZoneEkf::Upgrade(EstimatorState* state) const {
  const int n = model_.state_count(), nd = disturbance_count();
  if (nd == 0 || state->mean.size() != n || state->covariance.rows() != n ||
      state->covariance.cols() != n) {
    return false;
  }
  // A state stored before the filter estimated disturbances: they start at zero with the
  // prior variance, uncorrelated with the temperatures.
  state->mean.conservativeResize(n + nd);
  state->mean.tail(nd).setZero();
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(n + nd, n + nd);
  p.topLeftCorner(n, n) = state->covariance;
  p.bottomRightCorner(nd, nd).diagonal().setConstant(config_.initial_heat_disturbance_variance_w2);
  state->covariance = std::move(p);
  return true;
}

Eigen::VectorXd MultiZoneEkf::HeatDisturbanceW(const EstimatorState& state) const {
  const int n = model_.state_count(), nd = disturbance_count();
  if (nd == 0 || state.mean.size() != n + nd) return Eigen::VectorXd::Zero(model_.room_count());
  return state.mean.tail(nd);
}

Status MultiZoneEkf::CheckState(const EstimatorState& state) const {
  const int n = state_count();
  if (state.mean.size() != n || state.covariance.rows() != n || state.covariance.cols() != n) {
    return InvalidArgument("estimator state has the wrong size for this house");
  }
  return Status::Ok();
}

Status MultiZoneEkf::Correct(const RoomTemperatureMeasurement& y, EstimatorState* state,
                             Innovation* innovation) const {
  if (Status s = CheckState(*state); !s.ok()) return s;
  const int n = model_.room_count();
  if (y.temperature_k.size() != n || static_cast<int>(y.present.size()) != n) {
    return InvalidArgument("measurement must have one entry per room");
  }
  if (state->corrected) {
    return FailedPrecondition("estimate already corrected at this time; predict first");
  }
  std::vector<int> rooms;
  for (int i = 0; i < n; ++i) {
    if (!y.present[i]) continue;
    if (!std::isfinite(y.temperature_k(i))) {
      return InvalidArgument("room " + model_.room_ids()[i] + ": temperature is not finite");
    }
    rooms.push_back(i);
  }
  if (innovation != nullptr) *innovation = Innovation{};
  if (rooms.empty()) return Status::Ok();

  const int m = static_cast<int>(rooms.size());
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(m, state_count());
  Eigen::VectorXd values(m);
  for (int row = 0; row < m; ++row) {
    c(row, n + rooms[row]) = 1.0;  // C_d picks T_r (eq. 3.27)
    values(row) = y.temperature_k(rooms[row]);
  }
  const Eigen::MatrixXd r = config_.measurement_variance_k2 * Eigen::MatrixXd::Identity(m, m);
  Eigen::MatrixXd s;
  Eigen::VectorXd residual =
      KalmanMeasurementUpdate(c, r, values, &state->mean, &state->covariance, &s);
  state->corrected = true;
  if (innovation != nullptr) {
    innovation->rooms = std::move(rooms);
    innovation->residual_k = std::move(residual);
    innovation->covariance_k2 = std::move(s);
  }
  return Status::Ok();
}

Status MultiZoneEkf::Predict(const MultiZoneInput& u, const Disturbance& d,
                             EstimatorState* state) const {
  if (Status s = CheckState(*state); !s.ok()) return s;
  const int n = model_.room_count();
  if (u.flow_kg_per_s.size() != n) return InvalidArgument("input must have one flow per room");
  if (!u.flow_kg_per_s.allFinite() || !std::isfinite(u.supply_temperature_k) ||
      !std::isfinite(d.solar_intensity) || !std::isfinite(d.ambient_temperature_k)) {
    return InvalidArgument("inputs and disturbances must be finite");
  }
  if ((u.flow_kg_per_s.array() < 0.0).any()) return InvalidArgument("flows must be >= 0");
  // The Jacobian is taken at x_{k|k} before the mean moves (eq. 6.7). With disturbances the
  // augmented step is [x; w]+ = [f(x, u, d) + G_d w; w], Jacobian [[df/dx^T, G_d]; [0, I]].
  const int nx = model_.state_count(), nd = disturbance_count();
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Identity(nx + nd, nx + nd);
  jacobian.topLeftCorner(nx, nx) = model_.StateJacobian(u);
  Eigen::VectorXd next = model_.Step(state->mean.head(nx), u, d);
  if (nd > 0) {
    jacobian.topRightCorner(nx, nd) = model_.g_d();
    next += model_.g_d() * state->mean.tail(nd);
  }
  // The learnt daily gains are a known input over the sample that starts at time_s.
  if (model_.has_daily_gains()) next += model_.g_d() * model_.DailyGainsW(state->time_s);
  state->mean.head(nx) = next;
  KalmanCovariancePredict(jacobian, process_covariance_, &state->covariance);
  state->time_s += static_cast<int64_t>(std::llround(model_.sample_time_s()));
  state->corrected = false;
  return Status::Ok();
}

}  // namespace heatmpc
