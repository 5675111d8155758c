#include "core/sim/kpis.h"

#include <algorithm>
#include <cmath>

#include "core/common/units.h"

namespace heatmpc {

double NearestRankPercentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t rank = static_cast<size_t>(std::ceil(p * static_cast<double>(values.size())));
  return values[std::clamp<size_t>(rank, 1, values.size()) - 1];
}

KpiAccumulator::KpiAccumulator(std::vector<double> area_weights, const KpiOptions& options)
    : weights_(std::move(area_weights)),
      options_(options),
      cold_ks_(weights_.size(), 0.0),
      warm_ks_(weights_.size(), 0.0) {}

void KpiAccumulator::AddPlantSample(const PlantSample& s) {
  const std::vector<double>& t = *s.room_temperatures_k;
  const std::vector<double>& r = *s.references_k;
  double mean_t = 0.0, mean_r = 0.0;
  for (size_t i = 0; i < weights_.size(); ++i) {
    cold_ks_[i] += std::max(0.0, (r[i] - options_.band_k) - t[i]) * s.step_s;
    warm_ks_[i] += std::max(0.0, t[i] - (r[i] + options_.band_k)) * s.step_s;
    mean_t += weights_[i] * t[i];
    mean_r += weights_[i] * r[i];
  }
  squared_error_k2s_ += (mean_t - mean_r) * (mean_t - mean_r) * s.step_s;
  time_s_ += s.step_s;
  kpis_.heat_kwh += KilowattHoursFromWattSeconds(s.heat_w * s.step_s);
  kpis_.electric_kwh += KilowattHoursFromWattSeconds(s.electric_w * s.step_s);
  kpis_.grid_kwh += KilowattHoursFromWattSeconds(s.grid_w * s.step_s);
  kpis_.pv_kwh += KilowattHoursFromWattSeconds(s.pv_w * s.step_s);
  kpis_.cost_dkk += s.price_dkk_per_kwh * KilowattHoursFromWattSeconds(s.grid_w * s.step_s);
  if (s.compressor_started) ++kpis_.hp_starts;
  if (s.restart_refused) ++kpis_.refused_restarts;
}

void KpiAccumulator::AddControlStep(const Setpoints& setpoints, double step_ms,
                                    bool commanded_start) {
  ++kpis_.control_steps;
  if (setpoints.source == SetpointSource::kFallback) ++kpis_.fallback_steps;
  if (commanded_start) ++kpis_.controller_starts;
  step_ms_.push_back(step_ms);
}

Kpis KpiAccumulator::Finish() const {
  Kpis k = kpis_;
  k.discomfort_kh_per_zone.clear();
  for (size_t i = 0; i < weights_.size(); ++i) {
    const double zone_kh = (cold_ks_[i] + warm_ks_[i]) / kSecondsPerHour;
    k.discomfort_kh_per_zone.push_back(zone_kh);
    k.discomfort_kh_total += zone_kh;
    k.discomfort_cold_kh_total += cold_ks_[i] / kSecondsPerHour;
    k.discomfort_warm_kh_total += warm_ks_[i] / kSecondsPerHour;
    k.discomfort_kh_worst_zone = std::max(k.discomfort_kh_worst_zone, zone_kh);
  }
  if (!weights_.empty()) {
    k.discomfort_kh_mean_zone = k.discomfort_kh_total / static_cast<double>(weights_.size());
  }
  k.comfort_rms_mean_k = time_s_ > 0.0 ? std::sqrt(squared_error_k2s_ / time_s_) : 0.0;
  k.simulated_hours = time_s_ / kSecondsPerHour;
  k.step_ms_median = NearestRankPercentile(step_ms_, 0.5);
  k.step_ms_p99 = NearestRankPercentile(step_ms_, 0.99);
  k.step_ms_max = step_ms_.empty() ? 0.0 : *std::max_element(step_ms_.begin(), step_ms_.end());
  return k;
}

}  // namespace heatmpc
