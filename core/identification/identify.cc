// Identify: checks the data, fits (grey_box_fit.cc), validates (prediction.cc), decides.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/identification/identification.h"
#include "core/identification/internal/grey_box_fit.h"
#include "core/identification/internal/prediction_ekf.h"
#include "core/identification/internal/return_factors.h"
#include "core/identification/internal/single_zone_fit.h"
#include "core/model/heat_pump_model.h"
#include "core/model/multizone_model.h"

namespace heatmpc {
namespace {

using identification_internal::FilteredTemperatures;
using identification_internal::FitReturnFactors;
using identification_internal::FreeParameter;
using identification_internal::GaussNewtonVariance;
using identification_internal::GreyBoxProblem;
using identification_internal::HeatRmsW;
using identification_internal::LevenbergMarquardt;
using identification_internal::LmResult;
using identification_internal::ReturnFactorFit;

int HoldoutSamples(const IdentificationData& data, const IdentificationOptions& options) {
  return static_cast<int>(std::lround(options.holdout_s / data.sample_time_s));
}

std::string Format(const char* format, double a, double b = 0.0, double c = 0.0) {
  char text[256];
  std::snprintf(text, sizeof(text), format, a, b, c);
  return text;
}

// IdentificationOptions::should_stop said stop: no result (kUnavailable, reason cancelled).
Status CancelledFit(int iterations) {
  return Unavailable("the fit was cancelled after " + std::to_string(iterations) +
                     " iterations; nothing was kept")
      .WithReason("cancelled");
}

// RMS of the data residuals (scaled back to kelvin) over the measured samples.
double SimulationRmsK(const GreyBoxProblem& problem, const Eigen::VectorXd& r,
                      double measurement_std_k) {
  const int m = std::max(1, problem.measured_count());
  return measurement_std_k * std::sqrt(r.head(problem.data_residuals()).squaredNorm() / m);
}

// Fits the return factors on the fit window (eqs. 3.48-3.51) with the newly fitted
// dynamics' floor estimates and scores eq. 3.34 of the old and the new house on the holdout.
Status FitHeatModel(const HouseConfig& house, const IdentificationData& data, int fit_end,
                    const IdentificationOptions& options, IdentificationResult* result) {
  result->heat_rms_old_w = result->heat_rms_new_w = NAN;
  bool any = false;
  for (const IdentificationSample& s : data.samples) any = any || s.heat_w.has_value();
  if (!any) return Status::Ok();
  StatusOr<std::vector<Eigen::VectorXd>> filtered_new =
      FilteredTemperatures(result->house, data, options.prediction);
  if (!filtered_new.ok()) return filtered_new.status();
  const ReturnFactorFit fit = FitReturnFactors(result->house, data, *filtered_new, fit_end,
                                               options.heat_std_w, options.return_factor_prior_std);
  if (fit.samples == 0) return Status::Ok();
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    const double a = fit.return_factor(static_cast<int>(i));
    result->parameters.push_back({"/rooms/" + std::to_string(i) + "/return_factor",
                                  house.rooms[i].return_factor, a,
                                  fit.std_error(static_cast<int>(i))});
    result->house.rooms[i].return_factor = a;
  }
  StatusOr<std::vector<Eigen::VectorXd>> filtered_old =
      FilteredTemperatures(house, data, options.prediction);
  if (!filtered_old.ok()) return filtered_old.status();
  const int end = static_cast<int>(data.samples.size());
  result->heat_rms_old_w = HeatRmsW(house, data, *filtered_old, fit_end, end, nullptr);
  result->heat_rms_new_w =
      HeatRmsW(result->house, data, *filtered_new, fit_end, end, &result->heat_samples);
  return Status::Ok();
}

// The COP factor against eq. 4.18 (IdentificationResult::cop_factor): linear least squares
// of the measured heat on the curve's heat for the measured electric power and the Carnot
// COP of the sample's supply and outdoor temperatures.
void FitCopFactor(const HouseConfig& house, const IdentificationData& data, int fit_end,
                  IdentificationResult* result) {
  const HeatPumpModel pump(house.heat_pump);
  std::vector<double> model_w, measured_w;
  std::vector<bool> in_fit;
  for (size_t k = 0; k < data.samples.size(); ++k) {
    const IdentificationSample& s = data.samples[k];
    if (!s.heat_w || !s.electric_w || !s.heat_pump_on) continue;
    StatusOr<double> cop =
        HeatPumpModel::CarnotCop(s.supply_temperature_k, s.outdoor_temperature_k);
    if (!cop.ok()) continue;
    model_w.push_back(pump.HeatPowerW(*s.electric_w, *cop));
    measured_w.push_back(*s.heat_w);
    in_fit.push_back(static_cast<int>(k) < fit_end);
  }
  double mm = 0.0, hm = 0.0;
  int n = 0;
  for (size_t k = 0; k < model_w.size(); ++k) {
    if (!in_fit[k]) continue;
    mm += model_w[k] * model_w[k];
    hm += measured_w[k] * model_w[k];
    ++n;
  }
  if (n < 2 || !(mm > 0.0)) return;
  const double f = hm / mm;
  double ss = 0.0, old_ss = 0.0, new_ss = 0.0;
  int holdout = 0;
  for (size_t k = 0; k < model_w.size(); ++k) {
    if (in_fit[k]) {
      ss += (measured_w[k] - f * model_w[k]) * (measured_w[k] - f * model_w[k]);
    } else {
      old_ss += (measured_w[k] - model_w[k]) * (measured_w[k] - model_w[k]);
      new_ss += (measured_w[k] - f * model_w[k]) * (measured_w[k] - f * model_w[k]);
      ++holdout;
    }
  }
  result->cop_samples = n;
  result->cop_factor = f;
  result->cop_factor_std = std::sqrt(ss / (n - 1) / mm);
  if (holdout > 0) {
    result->cop_rms_old_w = std::sqrt(old_ss / holdout);
    result->cop_rms_new_w = std::sqrt(new_ss / holdout);
  }
}

// Measured against the old and the new house's predictions on the holdout
// (IdentificationResult::holdout_series): origins every longest horizon from its start.
Status HoldoutSeries(const HouseConfig& house, const IdentificationData& data, int fit_end,
                     const IdentificationOptions& options, IdentificationResult* result) {
  const std::vector<double>& h = options.prediction.horizons_h;
  const int segment =
      std::max(1, static_cast<int>(std::lround(*std::max_element(h.begin(), h.end()) * 3600.0 /
                                               data.sample_time_s)));
  StatusOr<std::vector<std::vector<double>>> old_k =
      SegmentPredictionsK(house, data, fit_end, segment, options.prediction);
  if (!old_k.ok()) return old_k.status();
  StatusOr<std::vector<std::vector<double>>> new_k =
      SegmentPredictionsK(result->house, data, fit_end, segment, options.prediction);
  if (!new_k.ok()) return new_k.status();
  result->holdout_sample_time_s = data.sample_time_s;
  result->holdout_origin_every_s = segment * data.sample_time_s;
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    IdentificationResult::RoomHoldoutSeries room{house.rooms[i].id, {}, (*old_k)[i], (*new_k)[i]};
    for (size_t k = fit_end; k < data.samples.size(); ++k) {
      const std::optional<double>& m = data.samples[k].room_temperature_k[i];
      room.measured_k.push_back(m ? *m : NAN);
    }
    result->holdout_series.push_back(std::move(room));
  }
  return Status::Ok();
}

}  // namespace

FieldProblems IdentificationOptions::Validate() const {
  FieldProblems problems;
  if (!(holdout_s > 0.0)) problems.push_back({"holdout_s", "must be > 0"});
  if (!(min_fit_s > 0.0)) problems.push_back({"min_fit_s", "must be > 0"});
  if (!(measurement_std_k > 0.0)) problems.push_back({"measurement_std_k", "must be > 0"});
  if (!(prior_log_std > 0.0)) problems.push_back({"prior_log_std", "must be > 0"});
  if (!(max_log_factor > 0.0)) problems.push_back({"max_log_factor", "must be > 0"});
  if (!(floor_initial_std_k > 0.0)) problems.push_back({"floor_initial_std_k", "must be > 0"});
  if (max_iterations < 1) problems.push_back({"max_iterations", "must be >= 1"});
  if (!(relative_tolerance > 0.0)) problems.push_back({"relative_tolerance", "must be > 0"});
  if (prediction.horizons_h.empty())
    problems.push_back({"prediction.horizons_h", "must not be empty"});
  for (double h : prediction.horizons_h) {
    if (!(h > 0.0)) {
      problems.push_back({"prediction.horizons_h", "every horizon must be > 0"});
      break;
    }
  }
  if (prediction.origin_stride < 1)
    problems.push_back({"prediction.origin_stride", "must be >= 1"});
  if (!(prediction.measurement_variance_k2 > 0.0)) {
    problems.push_back({"prediction.measurement_variance_k2", "must be > 0"});
  }
  if (!(prediction.floor_process_variance_k2 > 0.0 && prediction.room_process_variance_k2 > 0.0)) {
    problems.push_back({"prediction.floor_process_variance_k2, prediction.room_process_variance_k2",
                        "must be > 0"});
  }
  if (!(prediction.heat_disturbance_variance_w2 >= 0.0)) {
    problems.push_back({"prediction.heat_disturbance_variance_w2", "must be >= 0"});
  }
  if (!(min_total_improvement_fraction >= 0.0 && min_total_improvement_fraction < 1.0)) {
    problems.push_back({"min_total_improvement_fraction", "must be in [0, 1)"});
  }
  if (!(room_tolerance_k >= 0.0)) problems.push_back({"room_tolerance_k", "must be >= 0"});
  if (!(min_heated_fraction >= 0.0 && min_heated_fraction <= 1.0)) {
    problems.push_back({"min_heated_fraction", "must be in [0, 1]"});
  }
  if (!(heat_std_w > 0.0)) problems.push_back({"heat_std_w", "must be > 0"});
  if (!(return_factor_prior_std > 0.0))
    problems.push_back({"return_factor_prior_std", "must be > 0"});
  if (!(daily_gains_prior_std_w > 0.0))
    problems.push_back({"daily_gains_prior_std_w", "must be > 0"});
  if (!(daily_gains_max_w > 0.0 && daily_gains_max_w <= 10000.0)) {
    problems.push_back({"daily_gains_max_w", "must be in (0, 10000]"});
  }
  if (!(std::isfinite(max_wall_s) && max_wall_s >= 0.0)) {
    problems.push_back({"max_wall_s", "must be a finite number of seconds >= 0 (0: no budget)"});
  }
  if (!(single_zone_min_area_fraction > 0.0 && single_zone_min_area_fraction <= 1.0)) {
    problems.push_back({"single_zone_min_area_fraction", "must be in (0, 1]"});
  }
  return problems;
}

Status CheckIdentificationData(const HouseConfig& house, const IdentificationData& data,
                               const IdentificationOptions& options) {
  const size_t n = house.rooms.size();
  if (data.room_ids.size() != n) {
    return InvalidArgument("data have " + std::to_string(data.room_ids.size()) +
                           " rooms, the house " + std::to_string(n));
  }
  for (size_t i = 0; i < n; ++i) {
    if (data.room_ids[i] != house.rooms[i].id) {
      return InvalidArgument("data room " + std::to_string(i) + " is '" + data.room_ids[i] +
                             "', the house's is '" + house.rooms[i].id + "'");
    }
  }
  if (!(data.sample_time_s > 0.0)) return InvalidArgument("sample_time_s must be > 0");
  const int holdout = HoldoutSamples(data, options);
  const int min_fit = static_cast<int>(std::ceil(options.min_fit_s / data.sample_time_s));
  const int samples = static_cast<int>(data.samples.size());
  const int longest =
      static_cast<int>(std::lround(*std::max_element(options.prediction.horizons_h.begin(),
                                                     options.prediction.horizons_h.end()) *
                                   3600.0 / data.sample_time_s));
  if (holdout <= longest) {
    return InvalidArgument(
        Format("the holdout (%.1f h) must be longer than the longest horizon (%.1f h)",
               options.holdout_s / 3600.0, longest * data.sample_time_s / 3600.0));
  }
  if (samples < min_fit + holdout) {
    return InvalidArgument("too few samples: " + std::to_string(samples) + ", need at least " +
                           std::to_string(min_fit + holdout) + " (" +
                           Format("%.1f days to fit and %.1f to validate)",
                                  min_fit * data.sample_time_s / 86400.0,
                                  holdout * data.sample_time_s / 86400.0));
  }
  std::vector<int> measured(n, 0);
  std::vector<double> lo(n, std::numeric_limits<double>::infinity()), hi(n, -lo[0]);
  bool heated = false;
  for (int k = 0; k < samples; ++k) {
    const IdentificationSample& s = data.samples[k];
    const std::string at = "sample " + std::to_string(k) + ": ";
    if (k > 0 && std::abs(static_cast<double>(s.time_s - data.samples[k - 1].time_s) -
                          data.sample_time_s) > 1e-6) {
      return InvalidArgument(at + "not " + Format("%.0f s", data.sample_time_s) +
                             " after the previous one (gaps must be filled as missing rooms)");
    }
    if (s.room_temperature_k.size() != n || s.valves_open.size() != n) {
      return InvalidArgument(at + "needs one room temperature and one valve per room");
    }
    if (!std::isfinite(s.outdoor_temperature_k))
      return InvalidArgument(at + "outdoor temperature is not finite");
    if (!std::isfinite(s.solar_irradiance_w_m2))
      return InvalidArgument(at + "irradiance is not finite");
    if (!std::isfinite(s.supply_temperature_k))
      return InvalidArgument(at + "supply temperature is not finite");
    if (s.heat_w && !std::isfinite(*s.heat_w)) return InvalidArgument(at + "heat is not finite");
    if (s.electric_w && !(std::isfinite(*s.electric_w) && *s.electric_w >= 0.0)) {
      return InvalidArgument(at + "electric power must be finite and >= 0");
    }
    for (size_t i = 0; i < n; ++i) {
      const std::optional<double>& t = s.room_temperature_k[i];
      if (!t) continue;
      if (!std::isfinite(*t)) {
        return InvalidArgument(at + "room " + house.rooms[i].id +
                               ": temperature is not finite (leave it out to mark it missing)");
      }
      ++measured[i];
      lo[i] = std::min(lo[i], *t);
      hi[i] = std::max(hi[i], *t);
    }
    if (k < samples - holdout && s.heat_pump_on &&
        std::find(s.valves_open.begin(), s.valves_open.end(), true) != s.valves_open.end()) {
      heated = true;
    }
  }
  bool varies = false;
  for (size_t i = 0; i < n; ++i) {
    if (measured[i] == 0) {
      return InvalidArgument("room " + house.rooms[i].id + " has no measurement in the data");
    }
    if (hi[i] - lo[i] > 0.05) varies = true;
  }
  if (!varies) {
    return InvalidArgument(
        "the room temperatures are constant (no room varies by 0.05 K): "
        "the data cannot tell the parameters apart");
  }
  if (!heated) {
    return InvalidArgument(
        "the heat pump never heated an open circuit in the fit window: the "
        "floor parameters cannot be learnt");
  }
  return Status::Ok();
}

StatusOr<IdentificationResult> Identify(const HouseConfig& house, const IdentificationData& data,
                                        const IdentificationOptions& options) {
  if (Status s = ProblemsStatus("", options.Validate()); !s.ok()) return s;
  if (FieldProblems problems = ValidateHouse(house); !problems.empty()) {
    return InvalidArgument("house: " + JoinProblems(problems));
  }
  if (Status s = CheckIdentificationData(house, data, options); !s.ok()) return s;
  const auto start = std::chrono::steady_clock::now();
  const int samples = static_cast<int>(data.samples.size());
  const int holdout = HoldoutSamples(data, options);
  const int fit_end = samples - holdout;

  GreyBoxProblem problem(house, data, fit_end, options);
  const int p = problem.parameter_count();
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(p);
  Eigen::VectorXd r0;
  if (!problem.Residuals(theta, &r0)) return InvalidArgument("the model rejects the house");

  IdentificationResult result;
  result.fit.fit_rms_old_k = SimulationRmsK(problem, r0, options.measurement_std_k);
  result.fit.initial_cost = 0.5 * r0.squaredNorm();
  // Staged start (section 3.6.3): the rooms first with the walls held, then everything.
  // The daily gains profile, when fitted, joins last, from the RC fit's optimum: its hundreds
  // of columns make each iteration several times dearer (J^T J), and from there few are
  // needed.
  using Kind = FreeParameter::Kind;
  auto free_if = [&](auto keep) {
    std::vector<bool> free(p);
    for (int j = 0; j < p; ++j) free[j] = keep(problem.parameters()[j].kind);
    return free;
  };
  std::vector<std::vector<bool>> stages;
  if (options.staged && !house.inner_walls.empty()) {
    stages.push_back(free_if([](Kind k) { return k != Kind::kWall && k != Kind::kDailyGain; }));
  }
  if (options.staged && options.fit_daily_gains) {
    stages.push_back(free_if([](Kind k) { return k != Kind::kDailyGain; }));
  }
  stages.push_back(std::vector<bool>(p, true));
  // The stop hook first (a cancel wins over a budget), then the wall-clock budget.
  const auto deadline = start + std::chrono::duration<double>(options.max_wall_s);
  const identification_internal::LmStopCheck stop = [&] {
    using identification_internal::LmStop;
    if (options.should_stop && options.should_stop()) return LmStop::kCancelled;
    if (options.max_wall_s > 0.0 && std::chrono::steady_clock::now() >= deadline) {
      return LmStop::kBudget;
    }
    return LmStop::kNone;
  };
  LmResult lm;
  for (const std::vector<bool>& free : stages) {
    lm = LevenbergMarquardt(problem, theta, free, options.max_iterations,
                            options.relative_tolerance, stop);
    result.fit.iterations += lm.iterations;
    result.fit.simulations += lm.evaluations;
    theta = lm.theta;
    if (lm.stopped != identification_internal::LmStop::kNone) break;  // later stages too
  }
  if (lm.stopped == identification_internal::LmStop::kCancelled) {
    return CancelledFit(result.fit.iterations);
  }
  result.fit.budget_reached = lm.stopped == identification_internal::LmStop::kBudget;
  result.fit.final_cost = lm.final_cost;
  result.fit.converged = lm.converged;
  Eigen::VectorXd r;
  problem.Residuals(theta, &r);
  result.fit.fit_rms_new_k = SimulationRmsK(problem, r, options.measurement_std_k);
  result.house = problem.HouseFor(theta);
  result.held_parameters = problem.held();

  // Standard errors from the Gauss-Newton curvature: Cov(theta) = s^2 (J^T J)^-1 with s^2
  // the data residuals' variance (the measurement_std_k scaling cancels). theta is a log
  // factor, so the value's standard error is value * std(theta).
  const int dof = std::max(1, problem.measured_count() - p);
  const double s2 = r.head(problem.data_residuals()).squaredNorm() / dof;
  // A stopped fit has no curvature (lm.jacobian is empty): the errors stay NaN.
  const Eigen::VectorXd variance = lm.jacobian.cols() == p ? GaussNewtonVariance(lm.jacobian, s2)
                                                           : Eigen::VectorXd::Constant(p, NAN);
  for (int j = 0; j < p; ++j) {
    const FreeParameter& fp = problem.parameters()[j];
    if (fp.kind == FreeParameter::Kind::kFloorInitial) continue;
    const double value = fp.ValueFor(theta(j));
    // theta is a log factor (value * std(theta)), or for gains the value's offset in W.
    const double std_error = fp.kind == FreeParameter::Kind::kDailyGain
                                 ? std::sqrt(variance(j))
                                 : value * std::sqrt(variance(j));
    result.parameters.push_back({fp.path, fp.prior_value, value, std_error});
  }

  if (options.should_stop && options.should_stop()) {  // before the validation's filters
    return CancelledFit(result.fit.iterations);
  }
  if (options.fit_return_factors) {
    if (Status st = FitHeatModel(house, data, fit_end, options, &result); !st.ok()) return st;
  }
  FitCopFactor(house, data, fit_end, &result);
  // The single-zone model (section 4.2): its own fit, validation and verdict; an accepted
  // one replaces result.house.single_zone (single_zone_fit.cc).
  if (Status st = identification_internal::FitSingleZone(house, data, fit_end, options, &result);
      !st.ok()) {
    return st;
  }

  result.source = data.source;
  result.first_time_s = data.samples.front().time_s;
  result.holdout_start_s = data.samples[fit_end].time_s;
  result.end_time_s = data.samples.back().time_s + static_cast<int64_t>(data.sample_time_s);
  result.fit_samples = fit_end;
  result.holdout_samples = holdout;
  result.horizons_h = options.prediction.horizons_h;

  std::vector<int> counts;
  StatusOr<std::vector<std::vector<double>>> old_rms =
      PredictionRmsK(house, data, fit_end, options.prediction, &counts);
  if (!old_rms.ok()) return old_rms.status();
  StatusOr<std::vector<std::vector<double>>> new_rms =
      PredictionRmsK(result.house, data, fit_end, options.prediction, nullptr);
  if (!new_rms.ok()) return new_rms.status();
  if (Status st = HoldoutSeries(house, data, fit_end, options, &result); !st.ok()) return st;
  const size_t last = options.prediction.horizons_h.size() - 1;
  std::string worse;
  int rooms_compared = 0;
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    result.rooms.push_back({house.rooms[i].id, (*old_rms)[i], (*new_rms)[i], counts[i]});
    const double o = (*old_rms)[i][last], nw = (*new_rms)[i][last];
    if (!std::isfinite(o) || !std::isfinite(nw)) continue;  // not measured in the holdout
    ++rooms_compared;
    result.old_total_rms_k += o;
    result.new_total_rms_k += nw;
    if (nw > o + options.room_tolerance_k) {
      worse += (worse.empty() ? "" : ", ") + house.rooms[i].id + Format(" (%.3f -> %.3f K)", o, nw);
    }
  }
  result.fit.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string horizon = Format("%g h", options.prediction.horizons_h[last]);
  if (rooms_compared == 0) {
    result.reason = "no room is measured in the holdout: nothing to validate against";
    if (result.fit.budget_reached) {
      result.reason = "rejected: time budget of " + Format("%g s", options.max_wall_s) +
                      " reached after " + std::to_string(result.fit.iterations) + " iterations; " +
                      result.reason;
    }
    return result;
  }
  result.old_total_rms_k /= rooms_compared;
  result.new_total_rms_k /= rooms_compared;
  const double improvement = 1.0 - result.new_total_rms_k / result.old_total_rms_k;
  const std::string totals =
      "mean " + horizon +
      Format("-ahead RMS %.3f -> %.3f K", result.old_total_rms_k, result.new_total_rms_k) +
      Format(" (%.1f %% better, need %.1f %%)", 100.0 * improvement,
             100.0 * options.min_total_improvement_fraction);
  if (result.fit.budget_reached) {
    // Validated for the record (how far it got), never adopted: the fit did not finish.
    result.reason = "rejected: time budget of " + Format("%g s", options.max_wall_s) +
                    " reached after " + std::to_string(result.fit.iterations) + " iterations; " +
                    totals + (worse.empty() ? "" : "; worse " + horizon + " ahead in " + worse);
  } else if (!worse.empty()) {
    result.reason = "rejected: predicts worse " + horizon + " ahead in " + worse + "; " + totals;
  } else if (improvement < options.min_total_improvement_fraction) {
    result.reason = "rejected: too little improvement, " + totals;
  } else {
    result.accepted = true;
    result.reason = "accepted: no room worse " + horizon + " ahead; " + totals;
  }
  return result;
}

}  // namespace heatmpc
