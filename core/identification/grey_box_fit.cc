// The simulation-error least-squares problem (thesis eqs. 3.35-3.40) and its solver.
#include "core/identification/internal/grey_box_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/model/multizone_model.h"

namespace heatmpc::identification_internal {
namespace {

const char* const kRoomFields[] = {
    "floor_capacity_j_per_k",    "air_capacity_j_per_k",        "solar_gain_w",
    "floor_conductance_w_per_k", "ambient_conductance_w_per_k", "floor_bias"};

double& RoomField(RoomConfig& r, int field) {
  switch (field) {
    case 0:
      return r.floor_capacity_j_per_k;
    case 1:
      return r.air_capacity_j_per_k;
    case 2:
      return r.solar_gain_w;
    case 3:
      return r.floor_conductance_w_per_k;
    case 4:
      return r.ambient_conductance_w_per_k;
    default:
      return r.floor_bias;
  }
}

}  // namespace

GreyBoxProblem::GreyBoxProblem(const HouseConfig& prior, const IdentificationData& data,
                               int fit_end, const IdentificationOptions& options)
    : prior_(prior),
      data_(data),
      fit_end_(fit_end),
      measurement_std_k_(options.measurement_std_k),
      n_(static_cast<int>(prior.rooms.size())) {
  const double m = options.max_log_factor;
  // A room whose valve (almost) never opened while the heat pump ran says nothing about what
  // heat into its floor does: its slab only follows the air. C_f, U_f and b then stay at the
  // current values (the prior alone would let them drift to the bounds where the simulation
  // error is flat, and the comfort MPC would pour heat into a slab it thinks barely warms the
  // room). Thesis section 3.6 excited every valve (Table 2.1); a house under its own
  // thermostats may keep one shut for weeks.
  const int heated_needed =
      static_cast<int>(std::ceil(options.min_heated_fraction * static_cast<double>(fit_end)));
  for (int i = 0; i < n_; ++i) {
    int heated = 0;
    for (int k = 0; k < fit_end; ++k) {
      const IdentificationSample& sample = data.samples[k];
      if (sample.heat_pump_on && i < static_cast<int>(sample.valves_open.size()) &&
          sample.valves_open[i]) {
        ++heated;
      }
    }
    const bool floor_unexcited = heated < heated_needed;
    RoomConfig room = prior.rooms[i];
    for (int f = 0; f < 6; ++f) {
      const double v = RoomField(room, f);
      if (!(v > 0.0)) continue;  // a zero (no solar gain) stays zero: no log factor
      const std::string path = "/rooms/" + std::to_string(i) + "/" + kRoomFields[f];
      if (floor_unexcited && (f == 0 || f == 3 || f == 5)) {
        held_.push_back(path + ": valve open with heat in " + std::to_string(heated) + " of " +
                        std::to_string(fit_end) + " samples");
        continue;
      }
      FreeParameter p{FreeParameter::Kind::kRoom, i, f, v, -m, m, options.prior_log_std, path};
      // The house file requires b <= 1 (eq. 3.17: the floor cannot take more than the
      // water gives up).
      if (f == 5) p.upper = std::min(m, std::log(1.0 / v));
      parameters_.push_back(p);
    }
  }
  for (size_t l = 0; l < prior.inner_walls.size(); ++l) {
    const double v = prior.inner_walls[l].conductance_w_per_k;
    if (!(v > 0.0)) continue;
    parameters_.push_back({FreeParameter::Kind::kWall, static_cast<int>(l), 0, v, -m, m,
                           options.prior_log_std,
                           "/inner_walls/" + std::to_string(l) + "/conductance_w_per_k"});
  }
  // The daily internal gains profile (RoomConfig::daily_gains_w): 24 hourly values per room,
  // from the current profile (zeros when none) with a Gaussian prior towards it.
  if (options.fit_daily_gains) {
    for (int i = 0; i < n_; ++i) {
      const std::vector<double>& g = prior.rooms[i].daily_gains_w;
      for (int h = 0; h < kDailyGainHours; ++h) {
        const double v = g.empty() ? 0.0 : g[h];
        const double bound = options.daily_gains_max_w;
        parameters_.push_back(
            {FreeParameter::Kind::kDailyGain, i, h, v, -bound - v, bound - v,
             options.daily_gains_prior_std_w,
             "/rooms/" + std::to_string(i) + "/daily_gains_w/" + std::to_string(h)});
      }
    }
  }
  // Initial room air from the first measurement of each room; the floor starts as a free
  // parameter around the air temperature (the slab holds hours of history the data
  // cannot show at the first sample).
  room_initial_k_ = Eigen::VectorXd::Zero(n_);
  for (int i = 0; i < n_; ++i) {
    for (int k = 0; k < fit_end_; ++k) {
      if (data.samples[k].room_temperature_k[i]) {
        room_initial_k_(i) = *data.samples[k].room_temperature_k[i];
        break;
      }
    }
  }
  floor_guess_k_ = room_initial_k_;
  for (int i = 0; i < n_; ++i) {
    parameters_.push_back({FreeParameter::Kind::kFloorInitial, i, 0, floor_guess_k_(i), -15.0, 15.0,
                           options.floor_initial_std_k, ""});
  }
  data_residuals_ = (fit_end_ - 1) * n_;
  for (int k = 1; k < fit_end_; ++k) {
    for (int i = 0; i < n_; ++i) measured_count_ += data.samples[k].room_temperature_k[i] ? 1 : 0;
  }
}

HouseConfig GreyBoxProblem::HouseFor(const Eigen::VectorXd& theta) const {
  HouseConfig house = prior_;
  for (int j = 0; j < parameter_count(); ++j) {
    const FreeParameter& p = parameters_[j];
    if (p.kind == FreeParameter::Kind::kRoom) {
      RoomField(house.rooms[p.index], p.field) = p.ValueFor(theta(j));
    } else if (p.kind == FreeParameter::Kind::kWall) {
      house.inner_walls[p.index].conductance_w_per_k = p.ValueFor(theta(j));
    } else if (p.kind == FreeParameter::Kind::kDailyGain) {
      std::vector<double>& g = house.rooms[p.index].daily_gains_w;
      if (g.empty()) g.assign(kDailyGainHours, 0.0);
      g[p.field] = p.ValueFor(theta(j));
    }
  }
  return house;
}

Eigen::VectorXd GreyBoxProblem::FloorInitialK(const Eigen::VectorXd& theta) const {
  Eigen::VectorXd floor = floor_guess_k_;
  for (int j = 0; j < parameter_count(); ++j) {
    const FreeParameter& p = parameters_[j];
    if (p.kind == FreeParameter::Kind::kFloorInitial) floor(p.index) += theta(j);
  }
  return floor;
}

bool GreyBoxProblem::Residuals(const Eigen::VectorXd& theta, Eigen::VectorXd* r) const {
  StatusOr<MultiZoneModel> model = MultiZoneModel::Create(HouseFor(theta), data_.sample_time_s);
  if (!model.ok()) return false;
  r->resize(residual_count());
  Eigen::VectorXd x(2 * n_);
  x << FloorInitialK(theta), room_initial_k_;
  const double full_scale = prior_.solar.irradiance_full_scale_w_m2;
  MultiZoneInput u{Eigen::VectorXd::Zero(n_), 0.0};
  int row = 0;
  for (int k = 0; k + 1 < fit_end_; ++k) {
    const IdentificationSample& s = data_.samples[k];
    u.flow_kg_per_s = model->FlowsForValves(s.valves_open);
    if (!s.heat_pump_on) u.flow_kg_per_s.setZero();  // unheated water carries no heat
    u.supply_temperature_k = s.supply_temperature_k;
    const Disturbance d{std::max(0.0, s.solar_irradiance_w_m2) / full_scale,
                        s.outdoor_temperature_k};
    x = model->Step(x, u, d);
    if (model->has_daily_gains()) x.noalias() += model->g_d() * model->DailyGainsW(s.time_s);
    const IdentificationSample& next = data_.samples[k + 1];
    for (int i = 0; i < n_; ++i, ++row) {
      const std::optional<double>& y = next.room_temperature_k[i];
      (*r)(row) = y ? (x(n_ + i) - *y) / measurement_std_k_ : 0.0;
    }
  }
  if (!x.allFinite()) return false;
  for (int j = 0; j < parameter_count(); ++j) {
    (*r)(data_residuals_ + j) = theta(j) / parameters_[j].prior_std;
  }
  return true;
}

bool GreyBoxProblem::DailyGainJacobian(const Eigen::VectorXd& theta,
                                       const std::vector<int>& gain_parameters,
                                       Eigen::MatrixXd* columns) const {
  const int g = static_cast<int>(gain_parameters.size());
  columns->setZero(residual_count(), g);
  if (g == 0) return true;
  StatusOr<MultiZoneModel> model = MultiZoneModel::Create(HouseFor(theta), data_.sample_time_s);
  if (!model.ok()) return false;
  Eigen::MatrixXd sensitivity = Eigen::MatrixXd::Zero(2 * n_, g);
  MultiZoneInput u{Eigen::VectorXd::Zero(n_), 0.0};
  int row = 0;
  for (int k = 0; k + 1 < fit_end_; ++k) {
    const IdentificationSample& s = data_.samples[k];
    u.flow_kg_per_s = model->FlowsForValves(s.valves_open);
    if (!s.heat_pump_on) u.flow_kg_per_s.setZero();
    sensitivity = model->StateJacobian(u) * sensitivity;
    const int hour = DailyGainHour(s.time_s);
    for (int c = 0; c < g; ++c) {
      const FreeParameter& p = parameters_[gain_parameters[c]];
      if (p.field == hour) sensitivity.col(c) += model->g_d().col(p.index);
    }
    const IdentificationSample& next = data_.samples[k + 1];
    for (int i = 0; i < n_; ++i, ++row) {
      if (next.room_temperature_k[i]) {
        columns->row(row) = sensitivity.row(n_ + i) / measurement_std_k_;
      }
    }
  }
  for (int c = 0; c < g; ++c) {
    (*columns)(data_residuals_ + gain_parameters[c], c) =
        1.0 / parameters_[gain_parameters[c]].prior_std;
  }
  return true;
}

LmResult LevenbergMarquardt(const LeastSquaresProblem& problem, const Eigen::VectorXd& theta0,
                            const std::vector<bool>& free, int max_iterations,
                            double relative_tolerance, const LmStopCheck& stop) {
  const std::vector<FreeParameter>& params = problem.parameters();
  std::vector<int> columns;
  for (int j = 0; j < problem.parameter_count(); ++j) {
    if (free[j]) columns.push_back(j);
  }
  const int p = static_cast<int>(columns.size());
  LmResult out;
  out.theta = theta0;
  Eigen::VectorXd r, r_trial, r_step;
  problem.Residuals(out.theta, &r);
  ++out.evaluations;
  double cost = 0.5 * r.squaredNorm();
  out.initial_cost = cost;
  double lambda = 1e-2;
  Eigen::MatrixXd& jac = out.jacobian;
  // Whether to stop now; remembers the answer (a stop is final).
  auto stopping = [&]() {
    if (out.stopped == LmStop::kNone && stop) out.stopped = stop();
    return out.stopped != LmStop::kNone;
  };
  // The Jacobian's simulations between two stop checks: about 5 ms for 14 days of the
  // 11-room house (0.7 ms a simulation, docs/identification.md).
  constexpr int kStopCheckEvery = 8;
  // False when stopped part-way (jac is then incomplete).
  auto jacobian = [&](const Eigen::VectorXd& theta, const Eigen::VectorXd& r0) {
    // Forward differences: one simulation per free parameter (FreeParameter::DifferenceStep).
    jac.resize(r0.size(), p);
    std::vector<int> gain_parameters, gain_columns;
    for (int c = 0; c < p; ++c) {
      if (params[columns[c]].kind == FreeParameter::Kind::kDailyGain) {
        gain_parameters.push_back(columns[c]);
        gain_columns.push_back(c);
      }
    }
    Eigen::MatrixXd gains;
    const bool exact_gains = problem.DailyGainJacobian(theta, gain_parameters, &gains);
    for (size_t c = 0; exact_gains && c < gain_columns.size(); ++c) {
      jac.col(gain_columns[c]) = gains.col(static_cast<Eigen::Index>(c));
    }
    ++out.evaluations;
    int differenced = 0;
    for (int c = 0; c < p; ++c) {
      const int j = columns[c];
      if (exact_gains && params[j].kind == FreeParameter::Kind::kDailyGain) continue;
      if (++differenced % kStopCheckEvery == 0 && stopping()) return false;
      const double h = params[j].DifferenceStep();
      Eigen::VectorXd t = theta;
      t(j) += h;
      if (!problem.Residuals(t, &r_step)) {
        // The model rejects the forward point (a bound of the house file): look backwards;
        // if both fail the column is zero and the step leaves the parameter alone.
        t(j) -= 2 * h;
        jac.col(c) = problem.Residuals(t, &r_step) ? Eigen::VectorXd((r0 - r_step) / h)
                                                   : Eigen::VectorXd::Zero(r0.size());
      } else {
        jac.col(c) = (r_step - r0) / h;
      }
      ++out.evaluations;
    }
    return true;
  };
  for (out.iterations = 0; out.iterations < max_iterations; ++out.iterations) {
    if (stopping() || !jacobian(out.theta, r)) break;
    // J^T J from one triangle: with the gains profile J has hundreds of columns.
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(p, p);
    h.selfadjointView<Eigen::Lower>().rankUpdate(jac.transpose());
    h = h.selfadjointView<Eigen::Lower>();
    const Eigen::VectorXd g = jac.transpose() * r;
    bool improved = false;
    double new_cost = cost;
    for (int attempt = 0; attempt < 12 && !improved && !stopping(); ++attempt) {
      Eigen::MatrixXd a = h;
      for (int c = 0; c < p; ++c) a(c, c) += lambda * std::max(h(c, c), 1e-9);
      const Eigen::VectorXd step = a.ldlt().solve(-g);
      Eigen::VectorXd trial = out.theta;
      for (int c = 0; c < p; ++c) {
        const int j = columns[c];
        trial(j) = std::clamp(trial(j) + step(c), params[j].lower, params[j].upper);
      }
      ++out.evaluations;
      if (problem.Residuals(trial, &r_trial) && 0.5 * r_trial.squaredNorm() < cost) {
        new_cost = 0.5 * r_trial.squaredNorm();
        out.theta = trial;
        r = r_trial;
        lambda = std::max(lambda / 3.0, 1e-7);
        improved = true;
      } else {
        lambda *= 4.0;
      }
    }
    if (out.stopped != LmStop::kNone) break;  // the iteration was not finished
    if (!improved) {
      // No descent at any damping: a (local) minimum up to the finite-difference accuracy.
      out.converged = true;
      break;
    }
    const double drop = (cost - new_cost) / std::max(cost, 1e-300);
    cost = new_cost;
    if (drop < relative_tolerance) {
      out.converged = true;
      ++out.iterations;
      break;
    }
  }
  out.final_cost = cost;
  // The curvature at the optimum, for the standard errors; a stopped fit has none (its
  // point is not an optimum, and the stop is meant to take effect now).
  if (out.stopped != LmStop::kNone || !jacobian(out.theta, r)) out.jacobian.resize(0, 0);
  return out;
}

Eigen::VectorXd GaussNewtonVariance(const Eigen::MatrixXd& jacobian, double s2) {
  const Eigen::MatrixXd jtj = jacobian.transpose() * jacobian;
  Eigen::VectorXd variance = Eigen::VectorXd::Constant(jtj.rows(), NAN);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(jtj);
  if (eig.info() == Eigen::Success &&
      eig.eigenvalues().minCoeff() > 1e-12 * eig.eigenvalues().maxCoeff()) {
    variance = s2 * (eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
                     eig.eigenvectors().transpose())
                        .diagonal();
  }
  return variance;
}

}  // namespace heatmpc::identification_internal
