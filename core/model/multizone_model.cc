#include "core/model/multizone_model.h"

#include "core/model/discretisation.h"

namespace heatmpc {

StatusOr<MultiZoneModel> MultiZoneModel::Create(const HouseConfig& house, double sample_time_s) {
  if (FieldProblems problems = ValidateHouse(house); !problems.empty()) {
    return InvalidArgument("invalid house: " + JoinProblems(problems));
  }
  if (!(sample_time_s > 0.0)) return InvalidArgument("sample_time_s must be > 0");

  MultiZoneModel m;
  const int n = static_cast<int>(house.rooms.size());
  m.room_count_ = n;
  m.sample_time_s_ = sample_time_s;
  m.specific_heat_ = house.water_specific_heat_j_per_kg_k;
  m.capacities_.resize(2 * n);
  m.nominal_flow_.resize(n);
  m.floor_bias_.resize(n);
  m.return_factor_.resize(n);
  m.area_weights_.resize(n);
  m.a_rc_ = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  m.e_rc_ = Eigen::MatrixXd::Zero(2 * n, 2);
  const double total_area_m2 = house.TotalFloorAreaM2();

  for (int i = 0; i < n; ++i) {
    const RoomConfig& r = house.rooms[i];
    m.room_ids_.push_back(r.id);
    m.capacities_(i) = r.floor_capacity_j_per_k;
    m.capacities_(n + i) = r.air_capacity_j_per_k;
    m.nominal_flow_(i) = r.nominal_flow_kg_per_s;
    m.floor_bias_(i) = r.floor_bias;
    m.return_factor_(i) = r.return_factor;
    m.area_weights_(i) = r.floor_area_m2 / total_area_m2;
    if (!r.daily_gains_w.empty()) {
      if (m.daily_gains_w_.size() == 0)
        m.daily_gains_w_ = Eigen::MatrixXd::Zero(n, kDailyGainHours);
      for (int h = 0; h < kDailyGainHours && h < static_cast<int>(r.daily_gains_w.size()); ++h) {
        m.daily_gains_w_(i, h) = r.daily_gains_w[h];
      }
    }
    // Floor node (eq. 3.8, first line): -U_f T_f + U_f T_r + P.
    m.a_rc_(i, i) = -r.floor_conductance_w_per_k;
    m.a_rc_(i, n + i) = r.floor_conductance_w_per_k;
    // Room node: U_f T_f - (U_f + U_a + sum U_w) T_r + sum U_w T_l + s I_s + U_a T_a.
    m.a_rc_(n + i, i) = r.floor_conductance_w_per_k;
    m.a_rc_(n + i, n + i) = -(r.floor_conductance_w_per_k + r.ambient_conductance_w_per_k);
    // E_rc's room rows are [s, U_a] (docs/model-notes.md on eq. 3.12).
    m.e_rc_(n + i, 0) = r.solar_gain_w;
    m.e_rc_(n + i, 1) = r.ambient_conductance_w_per_k;
  }
  for (const InnerWallConfig& w : house.inner_walls) {
    const int i = n + house.RoomIndex(w.room_a);
    const int j = n + house.RoomIndex(w.room_b);
    // Symmetric coupling; the diagonal collects minus the sum (eq. 3.15).
    m.a_rc_(i, j) += w.conductance_w_per_k;
    m.a_rc_(j, i) += w.conductance_w_per_k;
    m.a_rc_(i, i) -= w.conductance_w_per_k;
    m.a_rc_(j, j) -= w.conductance_w_per_k;
  }

  const Eigen::VectorXd inverse_capacity = m.capacities_.cwiseInverse();
  m.a_ = inverse_capacity.asDiagonal() * m.a_rc_;
  Eigen::MatrixXd b_rc = Eigen::MatrixXd::Zero(2 * n, n);
  b_rc.topRows(n).setIdentity();
  m.b_ = inverse_capacity.asDiagonal() * b_rc;
  m.e_ = inverse_capacity.asDiagonal() * m.e_rc_;

  Eigen::MatrixXd inputs(2 * n, n + 2);
  inputs << m.b_, m.e_;
  DiscreteLinearSystem discrete = DiscretiseZeroOrderHold(m.a_, inputs, sample_time_s);
  m.a_d_ = std::move(discrete.a_d);
  m.b_d_ = discrete.b_d.leftCols(n);
  m.e_d_ = discrete.b_d.rightCols(2);
  // Heat straight into the room air (occupants, appliances, model error: the disturbance
  // the estimator learns, docs/models.md). Discretised on its own so that A_d, B_d and E_d
  // are exactly those of eq. 3.23.
  Eigen::MatrixXd g_rc = Eigen::MatrixXd::Zero(2 * n, n);
  g_rc.bottomRows(n).setIdentity();
  m.g_d_ = DiscretiseZeroOrderHold(m.a_, inverse_capacity.asDiagonal() * g_rc, sample_time_s).b_d;
  return m;
}

Eigen::MatrixXd MultiZoneModel::c_d() const {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(room_count_, 2 * room_count_);
  c.rightCols(room_count_).setIdentity();
  return c;
}

Eigen::VectorXd MultiZoneModel::DailyGainsW(int64_t time_s) const {
  if (!has_daily_gains()) return Eigen::VectorXd::Zero(room_count_);
  return daily_gains_w_.col(DailyGainHour(time_s));
}

Eigen::VectorXd MultiZoneModel::FlowsForValves(const std::vector<bool>& valves_open) const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(room_count_);
  for (int i = 0; i < room_count_ && i < static_cast<int>(valves_open.size()); ++i) {
    if (valves_open[i]) q(i) = nominal_flow_(i);
  }
  return q;
}

Eigen::VectorXd MultiZoneModel::HeatInflowsW(const Eigen::VectorXd& x,
                                             const MultiZoneInput& u) const {
  const auto floor = x.head(room_count_).array();
  return (specific_heat_ * u.flow_kg_per_s.array() * floor_bias_.array() *
          (u.supply_temperature_k - floor))
      .matrix();
}

Eigen::VectorXd MultiZoneModel::Step(const Eigen::VectorXd& x, const MultiZoneInput& u,
                                     const Disturbance& d) const {
  return a_d_ * x + e_d_ * d.AsVector() + b_d_ * HeatInflowsW(x, u);
}

Eigen::MatrixXd MultiZoneModel::StateJacobian(const MultiZoneInput& u) const {
  // d P_i / d T_f,i = -c b_i q_i; P does not depend on room temperatures.
  const Eigen::VectorXd dp_dtf = -specific_heat_ * floor_bias_.cwiseProduct(u.flow_kg_per_s);
  Eigen::MatrixXd jacobian = a_d_;
  jacobian.leftCols(room_count_) += b_d_ * dp_dtf.asDiagonal();
  return jacobian;
}

Eigen::VectorXd MultiZoneModel::Derivative(const Eigen::VectorXd& x,
                                           const Eigen::VectorXd& heat_inflows_w,
                                           const Disturbance& d) const {
  return a_ * x + b_ * heat_inflows_w + e_ * d.AsVector();
}

double MultiZoneModel::HeatConsumptionW(const Eigen::VectorXd& x, const MultiZoneInput& u) const {
  const double q_tot = u.flow_kg_per_s.sum();
  const double return_term =
      (u.flow_kg_per_s.array() * return_factor_.array() * x.head(room_count_).array()).sum();
  return specific_heat_ * (q_tot * u.supply_temperature_k - return_term);
}

double MultiZoneModel::MeanRoomTemperatureK(const Eigen::VectorXd& x) const {
  return area_weights_.dot(x.tail(room_count_));
}

double MultiZoneModel::MeanFloorTemperatureK(const Eigen::VectorXd& x) const {
  return area_weights_.dot(x.head(room_count_));
}

}  // namespace heatmpc
