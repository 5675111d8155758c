// The single-zone model's fit (thesis section 4.2): the multi-zone fit's approach
// (grey_box_fit.cc: log factors with bounds and a prior, multi-step simulation error,
// Levenberg-Marquardt, standard errors from J^T J) on the lumped model of eqs. 4.1-4.8.
#include "core/identification/internal/single_zone_fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "core/estimation/single_zone_kf.h"
#include "core/identification/internal/return_factors.h"
#include "core/model/single_zone_model.h"

namespace heatmpc::identification_internal {
namespace {

constexpr int kFields = 5;
const char* const kFieldNames[kFields] = {"floor_capacity_j_per_k", "air_capacity_j_per_k",
                                          "solar_gain_w", "floor_conductance_w_per_k",
                                          "ambient_conductance_w_per_k"};

double& Field(SingleZoneConfig& c, int field) {
  switch (field) {
    case 0:
      return c.floor_capacity_j_per_k;  // C-bar_f
    case 1:
      return c.air_capacity_j_per_k;  // C-bar_r
    case 2:
      return c.solar_gain_w;  // s-bar
    case 3:
      return c.floor_conductance_w_per_k;  // U-bar_f
    default:
      return c.ambient_conductance_w_per_k;  // U-bar_a
  }
}

std::string Format(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char text[256];
  std::snprintf(text, sizeof(text), format, a, b, c, d);
  return text;
}

}  // namespace

StatusOr<SingleZoneSeries> BuildSingleZoneSeries(const HouseConfig& house,
                                                 const HouseConfig& gains_house,
                                                 const IdentificationData& data,
                                                 const IdentificationOptions& options) {
  const int samples = static_cast<int>(data.samples.size());
  const size_t n = house.rooms.size();
  const double total_area_m2 = house.TotalFloorAreaM2();
  SingleZoneSeries series;
  series.sample_time_s = data.sample_time_s;
  bool needs_model_heat = false;
  for (const IdentificationSample& s : data.samples) {
    needs_model_heat = needs_model_heat || (!s.heat_w && s.heat_pump_on);
  }
  std::vector<Eigen::VectorXd> filtered;
  std::optional<MultiZoneModel> model;
  if (needs_model_heat) {
    StatusOr<std::vector<Eigen::VectorXd>> f =
        FilteredTemperatures(house, data, options.prediction);
    if (!f.ok()) return f.status();
    filtered = std::move(f).value();
    StatusOr<MultiZoneModel> m = MultiZoneModel::Create(house, data.sample_time_s);
    if (!m.ok()) return m.status();
    model = std::move(m).value();
  }
  for (int k = 0; k < samples; ++k) {
    const IdentificationSample& s = data.samples[k];
    series.time_s.push_back(s.time_s);
    // eq. 4.10 over the rooms measured, renormalised like AreaWeightedMeanK (eq. 7.4).
    double weighted = 0.0, area_m2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
      if (!s.room_temperature_k[i]) continue;
      weighted += house.rooms[i].floor_area_m2 * *s.room_temperature_k[i];
      area_m2 += house.rooms[i].floor_area_m2;
    }
    series.mean_room_k.push_back(area_m2 > 0.0 && area_m2 >= options.single_zone_min_area_fraction *
                                                                 total_area_m2
                                     ? std::optional<double>(weighted / area_m2)
                                     : std::nullopt);
    double heat_w = 0.0;
    if (s.heat_w) {
      heat_w = *s.heat_w;
      ++series.measured_heat;
    } else if (s.heat_pump_on) {
      MultiZoneInput u{model->FlowsForValves(s.valves_open), s.supply_temperature_k};
      heat_w = model->HeatInflowsW(filtered[k], u).sum();
    }
    series.heat_w.push_back(std::max(0.0, heat_w));
    series.disturbance.push_back(
        {std::max(0.0, s.solar_irradiance_w_m2) / house.solar.irradiance_full_scale_w_m2,
         s.outdoor_temperature_k});
    series.gains_w.push_back(gains_house.TotalDailyGainW(s.time_s));
  }
  return series;
}

SingleZoneProblem::SingleZoneProblem(const SingleZoneConfig& prior, const SingleZoneSeries& series,
                                     int fit_end, const IdentificationOptions& options)
    : prior_(prior),
      series_(series),
      fit_end_(fit_end),
      measurement_std_k_(options.measurement_std_k) {
  const double m = options.max_log_factor;
  SingleZoneConfig c = prior;
  for (int f = 0; f < kFields; ++f) {
    const double v = Field(c, f);
    if (!(v > 0.0)) continue;  // a zero solar gain stays zero: no log factor
    parameters_.push_back({FreeParameter::Kind::kSingleZone, 0, f, v, -m, m, options.prior_log_std,
                           std::string("/single_zone/") + kFieldNames[f]});
  }
  for (int k = 0; k < fit_end_; ++k) {
    if (series.mean_room_k[k]) {
      room_initial_k_ = *series.mean_room_k[k];
      break;
    }
  }
  // The lumped floor starts as a free parameter around the air (as in GreyBoxProblem).
  parameters_.push_back({FreeParameter::Kind::kFloorInitial, 0, 0, room_initial_k_, -15.0, 15.0,
                         options.floor_initial_std_k, ""});
  data_residuals_ = fit_end_ - 1;
  for (int k = 1; k < fit_end_; ++k) measured_count_ += series.mean_room_k[k] ? 1 : 0;
}

SingleZoneConfig SingleZoneProblem::ConfigFor(const Eigen::VectorXd& theta) const {
  SingleZoneConfig c = prior_;
  for (int j = 0; j < parameter_count(); ++j) {
    const FreeParameter& p = parameters_[j];
    if (p.kind == FreeParameter::Kind::kSingleZone) Field(c, p.field) = p.ValueFor(theta(j));
  }
  return c;
}

bool SingleZoneProblem::Residuals(const Eigen::VectorXd& theta, Eigen::VectorXd* r) const {
  StatusOr<SingleZoneModel> model =
      SingleZoneModel::Create(ConfigFor(theta), series_.sample_time_s);
  if (!model.ok()) return false;
  r->resize(data_residuals_ + parameter_count());
  Eigen::Vector2d x(room_initial_k_, room_initial_k_);
  for (int j = 0; j < parameter_count(); ++j) {
    if (parameters_[j].kind == FreeParameter::Kind::kFloorInitial)
      x(0) = parameters_[j].ValueFor(theta(j));
  }
  // The multi-step (open-loop simulation) error of eq. 3.39 on the lumped model (eq. 4.6),
  // the daily gains a known heat input into the air as in SingleZoneKf::Predict.
  for (int k = 0; k + 1 < fit_end_; ++k) {
    x = model->Step(x, series_.heat_w[k], series_.disturbance[k]) +
        model->g_d() * series_.gains_w[k];
    const std::optional<double>& y = series_.mean_room_k[k + 1];
    (*r)(k) = y ? (x(1) - *y) / measurement_std_k_ : 0.0;
  }
  if (!x.allFinite()) return false;
  for (int j = 0; j < parameter_count(); ++j) {
    (*r)(data_residuals_ + j) = theta(j) / parameters_[j].prior_std;
  }
  return true;
}

StatusOr<std::vector<double>> SingleZonePredictionRmsK(const HouseConfig& house,
                                                       const SingleZoneConfig& config,
                                                       const SingleZoneSeries& series, int from,
                                                       const PredictionOptions& options,
                                                       int* count) {
  // The KF of chapter 7 at the data's period with the validation tuning (not the house's
  // kf section, for the reason PredictionOptions gives).
  HouseConfig h = house;
  h.single_zone = config;
  h.kf.sample_time_s = series.sample_time_s;
  h.kf.measurement_variance_k2 = options.measurement_variance_k2;
  h.kf.floor_process_variance_k2 = options.floor_process_variance_k2;
  h.kf.room_process_variance_k2 = options.room_process_variance_k2;
  h.kf.heat_disturbance_variance_w2 = options.heat_disturbance_variance_w2;
  StatusOr<SingleZoneKf> kf = SingleZoneKf::Create(h);
  if (!kf.ok()) return kf.status();
  const SingleZoneModel& model = kf->model();
  const int samples = static_cast<int>(series.time_s.size());
  const int stride = std::max(1, options.origin_stride);
  std::vector<int> steps;
  for (double hours : options.horizons_h) {
    steps.push_back(
        std::max(1, static_cast<int>(std::lround(hours * 3600.0 / series.sample_time_s))));
  }
  const int longest = *std::max_element(steps.begin(), steps.end());
  std::vector<double> sum(steps.size(), 0.0);
  std::vector<int> counted(steps.size(), 0);
  EstimatorState state = kf->InitialState(series.time_s.front());
  for (int k = 0; k < samples; ++k) {
    if (series.mean_room_k[k]) {
      if (Status s = kf->Correct(*series.mean_room_k[k], &state); !s.ok()) return s;
    }
    if (k >= from && (k - from) % stride == 0 && k + longest < samples) {
      // As the flex MPC plans: the KF's estimate, its heat disturbance held.
      Eigen::Vector2d x = state.mean.head<2>();
      const double w = kf->HeatDisturbanceW(state);
      for (int j = 1; j <= longest; ++j) {
        const int in = k + j - 1;
        x = model.Step(x, series.heat_w[in], series.disturbance[in]) +
            model.g_d() * (w + series.gains_w[in]);
        const std::optional<double>& y = series.mean_room_k[k + j];
        if (!y) continue;
        for (size_t hzn = 0; hzn < steps.size(); ++hzn) {
          if (steps[hzn] != j) continue;
          sum[hzn] += (x(1) - *y) * (x(1) - *y);
          ++counted[hzn];
        }
      }
    }
    if (k + 1 < samples) {
      if (Status s = kf->Predict(series.heat_w[k], series.disturbance[k], &state); !s.ok()) {
        return s;
      }
    }
  }
  std::vector<double> rms(steps.size(), NAN);
  for (size_t hzn = 0; hzn < steps.size(); ++hzn) {
    if (counted[hzn] > 0) rms[hzn] = std::sqrt(sum[hzn] / counted[hzn]);
  }
  if (count) *count = counted.back();
  return rms;
}

Status FitSingleZone(const HouseConfig& house, const IdentificationData& data, int fit_end,
                     const IdentificationOptions& options, IdentificationResult* result) {
  SingleZoneIdentification& out = result->single_zone;
  out = SingleZoneIdentification{};
  if (!options.fit_single_zone) {
    out.reason = "not fitted: fit_single_zone is off";
    return Status::Ok();
  }
  const auto start = std::chrono::steady_clock::now();
  // P_h from the prior house (the model the data were collected with); the daily gains of
  // the result house, which the version's KF will add.
  StatusOr<SingleZoneSeries> series = BuildSingleZoneSeries(house, result->house, data, options);
  if (!series.ok()) return series.status();
  out.measured_heat_samples = series->measured_heat;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int k = 0; k < fit_end; ++k) {
    if (!series->mean_room_k[k]) continue;
    ++out.fit_samples;
    lo = std::min(lo, *series->mean_room_k[k]);
    hi = std::max(hi, *series->mean_room_k[k]);
  }
  const std::string area = Format("%.0f %%", 100.0 * options.single_zone_min_area_fraction);
  if (2 * out.fit_samples < fit_end) {
    out.reason = "not fitted: only " + std::to_string(out.fit_samples) + " of " +
                 std::to_string(fit_end) + " fit-window samples measure rooms covering " + area +
                 " of the floor area (need half)";
    return Status::Ok();
  }
  if (!(hi - lo > 0.05)) {
    out.reason =
        "not fitted: the mean room temperature is constant in the fit window (varies by less "
        "than 0.05 K)";
    return Status::Ok();
  }

  SingleZoneProblem problem(house.single_zone, *series, fit_end, options);
  const int p = problem.parameter_count();
  Eigen::VectorXd r0;
  if (!problem.Residuals(Eigen::VectorXd::Zero(p), &r0)) {
    return InvalidArgument("the single-zone model rejects the house's single_zone section");
  }
  auto rms_k = [&](const Eigen::VectorXd& r) {
    return options.measurement_std_k * std::sqrt(r.head(problem.data_residuals()).squaredNorm() /
                                                 std::max(1, problem.measured_count()));
  };
  out.fitted = true;
  out.fit.fit_rms_old_k = rms_k(r0);
  const LmResult lm =
      LevenbergMarquardt(problem, Eigen::VectorXd::Zero(p), std::vector<bool>(p, true),
                         options.max_iterations, options.relative_tolerance);
  out.fit.iterations = lm.iterations;
  out.fit.simulations = lm.evaluations;
  out.fit.initial_cost = lm.initial_cost;
  out.fit.final_cost = lm.final_cost;
  out.fit.converged = lm.converged;
  Eigen::VectorXd r;
  problem.Residuals(lm.theta, &r);
  out.fit.fit_rms_new_k = rms_k(r);
  const SingleZoneConfig fitted = problem.ConfigFor(lm.theta);

  // Standard errors as for the multi-zone fit (Identify): s^2 (J^T J)^-1, value * std(theta).
  const int dof = std::max(1, problem.measured_count() - p);
  const Eigen::VectorXd variance =
      GaussNewtonVariance(lm.jacobian, r.head(problem.data_residuals()).squaredNorm() / dof);
  for (int j = 0; j < p; ++j) {
    const FreeParameter& fp = problem.parameters()[j];
    if (fp.kind != FreeParameter::Kind::kSingleZone) continue;
    const double value = fp.ValueFor(lm.theta(j));
    out.parameters.push_back({fp.path, fp.prior_value, value, value * std::sqrt(variance(j))});
  }

  // Validation on the holdout, both with the result house's gains and the same series.
  StatusOr<std::vector<double>> old_rms = SingleZonePredictionRmsK(
      result->house, house.single_zone, *series, fit_end, options.prediction, &out.predictions);
  if (!old_rms.ok()) return old_rms.status();
  StatusOr<std::vector<double>> new_rms = SingleZonePredictionRmsK(
      result->house, fitted, *series, fit_end, options.prediction, nullptr);
  if (!new_rms.ok()) return new_rms.status();
  out.old_rms_k = *old_rms;
  out.new_rms_k = *new_rms;
  out.fit.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double o = out.old_rms_k.back(), nw = out.new_rms_k.back();
  const std::string horizon = Format("%g h", options.prediction.horizons_h.back());
  if (out.predictions == 0 || !std::isfinite(o) || !std::isfinite(nw)) {
    out.reason = "rejected: the mean room temperature is not measured " + horizon +
                 " after any holdout origin: nothing to validate against";
    return Status::Ok();
  }
  const double improvement = 1.0 - nw / o;
  const std::string totals =
      "mean room temperature " + horizon +
      Format("-ahead RMS %.3f -> %.3f K (%.1f %% better, need %.1f %%)", o, nw, 100.0 * improvement,
             100.0 * options.min_total_improvement_fraction);
  if (nw > o + options.room_tolerance_k) {
    out.reason = "rejected: predicts worse, " + totals;
  } else if (improvement < options.min_total_improvement_fraction) {
    out.reason = "rejected: too little improvement, " + totals;
  } else {
    out.accepted = true;
    out.reason = "accepted: " + totals;
    result->house.single_zone = fitted;
  }
  return Status::Ok();
}

}  // namespace heatmpc::identification_internal
