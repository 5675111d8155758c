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

  auto input = [&](const IdentificationSample& s) {
    MultiZoneInput u{model.FlowsForValves(s.valves_open), s.supply_temperature_k};
    if (!s.heat_pump_on) u.flow_kg_per_s.setZero();
    return u;
  };
  auto disturbance = [&](const IdentificationSample& s) {
    return Disturbance{
        std::max(0.0, s.solar_irradiance_w_m2) / house.solar.irradiance_full_scale_w_m2,
        s.outdoor_temperature_k};
  };

  EstimatorState state = ekf->InitialState(data.samples.front().time_s);
  RoomTemperatureMeasurement y{Eigen::VectorXd::Zero(n), std::vector<bool>(n, false)};
  for (int k = 0; k < samples; ++k) {
    const IdentificationSample& s = data.samples[k];
    for (int i = 0; i < n; ++i) {
      y.present[i] = s.room_temperature_k[i].has_value();
      y.temperature_k(i) = y.present[i] ? *s.room_temperature_k[i] : 0.0;
    }
    Status corrected = ekf->Correct(y, &state);
    if (!corrected.ok()) return corrected;
    if (k >= from && (k - from) % origin_stride == 0 && k + longest < samples) {
      // Predict like the MPCs plan: temperatures from the filter, its heat disturbances
      // (offset-free estimation) held constant over the horizon.
      Eigen::VectorXd x = MultiZoneEkf::Temperatures(state, n);
      const Eigen::VectorXd w = ekf->HeatDisturbanceW(state);
      for (int j = 1; j <= longest; ++j) {
        const IdentificationSample& in = data.samples[k + j - 1];
        x = model.Step(x, input(in), disturbance(in)) + model.g_d() * w;
        // The learnt daily gains are known ahead like the weather (a routine).
        if (model.has_daily_gains()) x.noalias() += model.g_d() * model.DailyGainsW(in.time_s);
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
    }
    if (k + 1 < samples) {
      Status predicted = ekf->Predict(input(s), disturbance(s), &state);
      if (!predicted.ok()) return predicted;
    }
  }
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
  auto input = [&](const IdentificationSample& s) {
    MultiZoneInput u{model.FlowsForValves(s.valves_open), s.supply_temperature_k};
    if (!s.heat_pump_on) u.flow_kg_per_s.setZero();
    return u;
  };
  auto disturbance = [&](const IdentificationSample& s) {
    return Disturbance{
        std::max(0.0, s.solar_irradiance_w_m2) / house.solar.irradiance_full_scale_w_m2,
        s.outdoor_temperature_k};
  };
  EstimatorState state = ekf->InitialState(data.samples.front().time_s);
  RoomTemperatureMeasurement y{Eigen::VectorXd::Zero(n), std::vector<bool>(n, false)};
  for (int k = 0; k < samples; ++k) {
    const IdentificationSample& s = data.samples[k];
    for (int i = 0; i < n; ++i) {
      y.present[i] = s.room_temperature_k[i].has_value();
      y.temperature_k(i) = y.present[i] ? *s.room_temperature_k[i] : 0.0;
    }
    Status corrected = ekf->Correct(y, &state);
    if (!corrected.ok()) return corrected;
    if (k >= from && (k - from) % segment == 0) {
      Eigen::VectorXd x = MultiZoneEkf::Temperatures(state, n);
      const Eigen::VectorXd w = ekf->HeatDisturbanceW(state);
      for (int i = 0; i < n; ++i) out[i][k - from] = x(n + i);
      for (int j = 1; j < segment && k + j < samples; ++j) {
        const IdentificationSample& in = data.samples[k + j - 1];
        x = model.Step(x, input(in), disturbance(in)) + model.g_d() * w;
        if (model.has_daily_gains()) x.noalias() += model.g_d() * model.DailyGainsW(in.time_s);
        for (int i = 0; i < n; ++i) out[i][k + j - from] = x(n + i);
      }
    }
    if (k + 1 < samples) {
      Status predicted = ekf->Predict(input(s), disturbance(s), &state);
      if (!predicted.ok()) return predicted;
    }
  }
  return out;
}

}  // namespace heatmpc
