// Return factors (thesis section 3.6.6, eqs. 3.48-3.51).
#include "core/identification/internal/return_factors.h"

#include <algorithm>
#include <cmath>

#include "core/estimation/multizone_ekf.h"
#include "core/identification/internal/prediction_ekf.h"

namespace heatmpc::identification_internal {
namespace {

bool Heated(const IdentificationSample& s) {
  return s.heat_pump_on && s.heat_w.has_value() &&
         std::find(s.valves_open.begin(), s.valves_open.end(), true) != s.valves_open.end();
}

// q_i = q-bar_i v_i (eq. 3.3), kg/s.
Eigen::VectorXd Flows(const HouseConfig& house, const IdentificationSample& s) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(static_cast<int>(house.rooms.size()));
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    if (s.valves_open[i]) q(i) = house.rooms[i].nominal_flow_kg_per_s;
  }
  return q;
}

}  // namespace

StatusOr<std::vector<Eigen::VectorXd>> FilteredTemperatures(const HouseConfig& house,
                                                            const IdentificationData& data,
                                                            const PredictionOptions& options) {
  StatusOr<MultiZoneEkf> ekf = PredictionEkf(house, data, options);
  if (!ekf.ok()) return ekf.status();
  const MultiZoneModel& model = ekf->model();
  const int n = model.room_count();
  std::vector<Eigen::VectorXd> out;
  EstimatorState state = ekf->InitialState(data.samples.front().time_s);
  RoomTemperatureMeasurement y{Eigen::VectorXd::Zero(n), std::vector<bool>(n, false)};
  for (size_t k = 0; k < data.samples.size(); ++k) {
    const IdentificationSample& s = data.samples[k];
    for (int i = 0; i < n; ++i) {
      y.present[i] = s.room_temperature_k[i].has_value();
      y.temperature_k(i) = y.present[i] ? *s.room_temperature_k[i] : 0.0;
    }
    if (Status c = ekf->Correct(y, &state); !c.ok()) return c;
    out.push_back(MultiZoneEkf::Temperatures(state, n));
    MultiZoneInput u{model.FlowsForValves(s.valves_open), s.supply_temperature_k};
    if (!s.heat_pump_on) u.flow_kg_per_s.setZero();
    const Disturbance d{
        std::max(0.0, s.solar_irradiance_w_m2) / house.solar.irradiance_full_scale_w_m2,
        s.outdoor_temperature_k};
    if (Status p = ekf->Predict(u, d, &state); !p.ok()) return p;
  }
  return out;
}

ReturnFactorFit FitReturnFactors(const HouseConfig& house, const IdentificationData& data,
                                 const std::vector<Eigen::VectorXd>& filtered, int end,
                                 double heat_std_w, double prior_std) {
  const int n = static_cast<int>(house.rooms.size());
  const double c = house.water_specific_heat_j_per_kg_k;
  Eigen::VectorXd prior(n);
  for (int i = 0; i < n; ++i) prior(i) = house.rooms[i].return_factor;
  // Normal equations of [X / sigma; I / prior_std] a = [Y / sigma; prior / prior_std].
  Eigen::MatrixXd h = Eigen::MatrixXd::Identity(n, n) / (prior_std * prior_std);
  Eigen::VectorXd g = prior / (prior_std * prior_std);
  Eigen::VectorXd seen = Eigen::VectorXd::Zero(n);
  ReturnFactorFit fit;
  std::vector<std::pair<Eigen::VectorXd, double>> rows;
  for (int k = 0; k < end; ++k) {
    const IdentificationSample& s = data.samples[k];
    if (!Heated(s)) continue;
    const Eigen::VectorXd q = Flows(house, s);
    // eq. 3.50/3.51 scaled to watts: row c q_i T_f,i, right side c q_tot T_out - P_h.
    const Eigen::VectorXd x = c * q.cwiseProduct(filtered[k].head(n)) / heat_std_w;
    const double y = (c * q.sum() * s.supply_temperature_k - *s.heat_w) / heat_std_w;
    h += x * x.transpose();
    g += x * y;
    seen += q;
    rows.emplace_back(x, y);
    ++fit.samples;
  }
  fit.return_factor = h.ldlt().solve(g);
  double sse = 0.0;
  for (const auto& [x, y] : rows) sse += std::pow(x.dot(fit.return_factor) - y, 2);
  const double s2 = rows.size() > static_cast<size_t>(n) ? sse / (rows.size() - n) : NAN;
  const Eigen::MatrixXd cov = s2 * h.inverse();
  fit.std_error = cov.diagonal().cwiseSqrt();
  for (int i = 0; i < n; ++i) {
    if (seen(i) <= 0.0) {
      fit.return_factor(i) = prior(i);
      fit.std_error(i) = NAN;
    }
    fit.return_factor(i) = std::clamp(fit.return_factor(i), 0.5, 1.5);
  }
  return fit;
}

double HeatRmsW(const HouseConfig& house, const IdentificationData& data,
                const std::vector<Eigen::VectorXd>& filtered, int from, int end, int* count) {
  const int n = static_cast<int>(house.rooms.size());
  const double c = house.water_specific_heat_j_per_kg_k;
  double sum = 0.0;
  int m = 0;
  for (int k = from; k < end; ++k) {
    const IdentificationSample& s = data.samples[k];
    if (!Heated(s)) continue;
    const Eigen::VectorXd q = Flows(house, s);
    double predicted = c * q.sum() * s.supply_temperature_k;  // eq. 3.34
    for (int i = 0; i < n; ++i)
      predicted -= c * q(i) * house.rooms[i].return_factor * filtered[k](i);
    sum += std::pow(predicted - *s.heat_w, 2);
    ++m;
  }
  if (count) *count = m;
  return m > 0 ? std::sqrt(sum / m) : NAN;
}

}  // namespace heatmpc::identification_internal
