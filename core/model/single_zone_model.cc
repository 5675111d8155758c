#include "core/model/single_zone_model.h"

#include <cmath>

#include "core/model/discretisation.h"

namespace heatmpc {

StatusOr<SingleZoneModel> SingleZoneModel::Create(const SingleZoneConfig& s, double sample_time_s) {
  for (double v : {s.floor_capacity_j_per_k, s.air_capacity_j_per_k, s.floor_conductance_w_per_k,
                   s.ambient_conductance_w_per_k, sample_time_s}) {
    if (!std::isfinite(v) || v <= 0.0) {
      return InvalidArgument("single-zone capacities, conductances and sample time must be > 0");
    }
  }
  SingleZoneModel m;
  m.sample_time_s_ = sample_time_s;
  const double cf = s.floor_capacity_j_per_k, cr = s.air_capacity_j_per_k;
  const double uf = s.floor_conductance_w_per_k, ua = s.ambient_conductance_w_per_k;
  m.a_ << -uf / cf, uf / cf, uf / cr, -(uf + ua) / cr;  // eq. 4.3
  m.b_ << 1.0 / cf, 0.0;
  m.e_ << 0.0, 0.0, s.solar_gain_w / cr, ua / cr;
  Eigen::MatrixXd inputs(2, 3);
  inputs << m.b_, m.e_;
  DiscreteLinearSystem discrete = DiscretiseZeroOrderHold(m.a_, inputs, sample_time_s);
  m.a_d_ = discrete.a_d;
  m.b_d_ = discrete.b_d.col(0);
  m.e_d_ = discrete.b_d.rightCols(2);
  // Heat straight into the room air (the KF's disturbance), discretised on its own.
  m.g_d_ = DiscretiseZeroOrderHold(m.a_, Eigen::Vector2d(0.0, 1.0 / cr), sample_time_s).b_d.col(0);
  return m;
}

}  // namespace heatmpc
