// Open-loop prediction error of a house's model on data (the validation of Identify).
#include <algorithm>
#include <cmath>

#include "core/estimation/multizone_ekf.h"
#include "core/identification/identification.h"
#include "core/identification/internal/prediction_ekf.h"

namespace heatmpc {

StatusOr<MultiZoneEkf> PredictionEkf(const HouseConfig& house, const IdentificationData& data,
                                     const PredictionOptions& options) {
  HouseConfig h = house;
  h.ekf.sample_time_s = data.sample_time_s;  // the filter runs at the data's period
  h.ekf.measurement_variance_k2 = options.measurement_variance_k2;
  h.ekf.floor_process_variance_k2 = options.floor_process_variance_k2;
  h.ekf.room_process_variance_k2 = options.room_process_variance_k2;
  h.ekf.heat_disturbance_variance_w2 = options.heat_disturbance_variance_w2;
  return MultiZoneEkf::Create(h);
}

namespace {

// The inputs of a sample, held over it (eq. 3.26): no flow when the heat pump did not run.
MultiZoneInput SampleInput(const MultiZoneModel& model, const IdentificationSample& s) {
  MultiZoneInput u{model.FlowsForValves(s.valves_open), s.supply_temperature_k};
  if (!s.heat_pump_on) u.flow_kg_per_s.setZero();
  return u;
}

Disturbance SampleDisturbance(const HouseConfig& house, const IdentificationSample& s) {
  return Disturbance{
      std::max(0.0, s.solar_irradiance_w_m2) / house.solar.irradiance_full_scale_w_m2,
      s.outdoor_temperature_k};
}

// One open-loop step over sample s, as the MPCs plan: the filter's heat disturbances w held,
// the learnt daily gains known ahead like the weather (a routine).
Eigen::VectorXd OpenLoopStep(const HouseConfig& house, const MultiZoneModel& model,
                             const Eigen::VectorXd& x, const Eigen::VectorXd& w,
                             const IdentificationSample& s) {
  Eigen::VectorXd next =
      model.Step(x, SampleInput(model, s), SampleDisturbance(house, s)) + model.g_d() * w;
  if (model.has_daily_gains()) next.noalias() += model.g_d() * model.DailyGainsW(s.time_s);
  return next;
}

// Runs the filter over every sample (correct with the sample's rooms, then predict over it);
// at_origin(k, state) sees the estimate after sample k's correction.
template <typename AtOrigin>
Status RunFilter(const HouseConfig& house, const MultiZoneEkf& ekf, const IdentificationData& data,
                 AtOrigin&& at_origin) {
  const MultiZoneModel& model = ekf.model();
  const int n = model.room_count();
  const int samples = static_cast<int>(data.samples.size());
  EstimatorState state = ekf.InitialState(data.samples.front().time_s);
  RoomTemperatureMeasurement y{Eigen::VectorXd::Zero(n), std::vector<bool>(n, false)};
  for (int k = 0; k < samples; ++k) {
    const IdentificationSample& s = data.samples[k];
    for (int i = 0; i < n; ++i) {
      y.present[i] = s.room_temperature_k[i].has_value();
      y.temperature_k(i) = y.present[i] ? *s.room_temperature_k[i] : 0.0;
    }
    if (Status corrected = ekf.Correct(y, &state); !corrected.ok()) return corrected;
    at_origin(k, state);
    if (k + 1 < samples) {
      Status predicted = ekf.Predict(SampleInput(model, s), SampleDisturbance(house, s), &state);
      if (!predicted.ok()) return predicted;
    }
  }
  return Status::Ok();
}

}  // namespace

StatusOr<std::vector<std::vector<double>>> PredictionRmsK(const HouseConfig& house,
                                                          const IdentificationData& data, int from,
                                                          const PredictionOptions& options,
                                                          std::vector<int>* counts) {
  const std::vector<double>& horizons_h = options.horizons_h;
  const int origin_stride = std::max(1, options.origin_stride);
  StatusOr<MultiZoneEkf> ekf = PredictionEkf(house, data, options);
  if (!ekf.ok()) return ekf.status();
  const MultiZoneModel& model = ekf->model();
  const int n = model.room_count();
  const int samples = static_cast<int>(data.samples.size());
  std::vector<int> steps;
  for (double hours : horizons_h) {
    steps.push_back(
        std::max(1, static_cast<int>(std::lround(hours * 3600.0 / data.sample_time_s))));
  }
  const int longest = *std::max_element(steps.begin(), steps.end());
  std::vector<std::vector<double>> sum(n, std::vector<double>(steps.size(), 0.0));
  std::vector<std::vector<int>> count(n, std::vector<int>(steps.size(), 0));
  Status run = RunFilter(house, *ekf, data, [&](int k, const EstimatorState& state) {
    if (k < from || (k - from) % origin_stride != 0 || k + longest >= samples) return;
    Eigen::VectorXd x = MultiZoneEkf::Temperatures(state, n);
    const Eigen::VectorXd w = ekf->HeatDisturbanceW(state);
    for (int j = 1; j <= longest; ++j) {
      x = OpenLoopStep(house, model, x, w, data.samples[k + j - 1]);
      for (size_t hzn = 0; hzn < steps.size(); ++hzn) {
        if (steps[hzn] != j) continue;
        for (int i = 0; i < n; ++i) {
          const std::optional<double>& m = data.samples[k + j].room_temperature_k[i];
          if (!m) continue;
          sum[i][hzn] += (x(n + i) - *m) * (x(n + i) - *m);
          ++count[i][hzn];
        }
      }
    }
  });
  if (!run.ok()) return run;
  std::vector<std::vector<double>> rms(n, std::vector<double>(steps.size(), NAN));
  if (counts) counts->assign(n, 0);
  for (int i = 0; i < n; ++i) {
    for (size_t hzn = 0; hzn < steps.size(); ++hzn) {
      if (count[i][hzn] > 0) rms[i][hzn] = std::sqrt(sum[i][hzn] / count[i][hzn]);
    }
    if (counts) (*counts)[i] = count[i].back();
  }
  return rms;
}

StatusOr<std::vector<std::vector<double>>> SegmentPredictionsK(const HouseConfig& house,
                                                               const IdentificationData& data,
                                                               int from, int segment_samples,
                                                               const PredictionOptions& options) {
  StatusOr<MultiZoneEkf> ekf = PredictionEkf(house, data, options);
  if (!ekf.ok()) return ekf.status();
  const MultiZoneModel& model = ekf->model();
  const int n = model.room_count();
  const int samples = static_cast<int>(data.samples.size());
  const int segment = std::max(1, segment_samples);
  std::vector<std::vector<double>> out(n, std::vector<double>(std::max(0, samples - from), NAN));
  Status run = RunFilter(house, *ekf, data, [&](int k, const EstimatorState& state) {
    if (k < from || (k - from) % segment != 0) return;
    Eigen::VectorXd x = MultiZoneEkf::Temperatures(state, n);
    const Eigen::VectorXd w = ekf->HeatDisturbanceW(state);
    for (int i = 0; i < n; ++i) out[i][k - from] = x(n + i);
    for (int j = 1; j < segment && k + j < samples; ++j) {
      x = OpenLoopStep(house, model, x, w, data.samples[k + j - 1]);
      for (int i = 0; i < n; ++i) out[i][k + j - from] = x(n + i);
    }
  });
  if (!run.ok()) return run;
  return out;
}

}  // namespace heatmpc
