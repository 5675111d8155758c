#include "core/kpis/kpis.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/common/units.h"

namespace heatmpc {
namespace {

constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

bool Known(double v) { return !std::isnan(v); }

// Value of a held series at t: the newest point at or before t, if not older than hold_s.
class HeldCursor {
 public:
  HeldCursor(const HeldSeries& s, double hold_s) : s_(s), hold_s_(hold_s) {}
  double At(int64_t t) {
    while (next_ < s_.time_s.size() && s_.time_s[next_] <= t) ++next_;
    if (next_ == 0) return kUnknown;
    const size_t i = next_ - 1;
    return static_cast<double>(t - s_.time_s[i]) < hold_s_ ? s_.value[i] : kUnknown;
  }

 private:
  const HeldSeries& s_;
  double hold_s_;
  size_t next_ = 0;
};

void AddChangePoints(const HeldSeries& s, double hold_s, int64_t from_s, int64_t to_s,
                     std::vector<int64_t>* out) {
  for (int64_t t : s.time_s) {
    if (t > from_s && t < to_s) out->push_back(t);
    const int64_t expires = t + static_cast<int64_t>(std::ceil(hold_s));
    if (expires > from_s && expires < to_s) out->push_back(expires);
  }
}

}  // namespace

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
      warm_ks_(weights_.size(), 0.0),
      error_ks_(weights_.size(), 0.0),
      error_known_s_(weights_.size(), 0.0) {}

void KpiAccumulator::AddInterval(const KpiInterval& in) {
  const double dt = in.duration_s;
  if (!(dt > 0.0)) return;
  time_s_ += dt;
  const std::vector<double>& t = *in.room_temperature_k;
  const std::vector<double>& r = *in.reference_k;
  const double band_cold_k = options_.ColdK(), band_warm_k = options_.WarmK();
  double mean_t = 0.0, mean_r = 0.0;
  bool all_known = !weights_.empty();
  for (size_t i = 0; i < weights_.size(); ++i) {
    if (!Known(t[i]) || !Known(r[i])) {
      all_known = false;
      continue;
    }
    cold_ks_[i] += std::max(0.0, (r[i] - band_cold_k) - t[i]) * dt;
    warm_ks_[i] += std::max(0.0, t[i] - (r[i] + band_warm_k)) * dt;
    error_ks_[i] += (t[i] - r[i]) * dt;
    error_known_s_[i] += dt;
    room_squared_k2s_ += (t[i] - r[i]) * (t[i] - r[i]) * dt;
    room_known_s_ += dt;
    mean_t += weights_[i] * t[i];
    mean_r += weights_[i] * r[i];
  }
  if (all_known) {
    mean_squared_k2s_ += (mean_t - mean_r) * (mean_t - mean_r) * dt;
    mean_known_s_ += dt;
  }
  if (Known(in.electric_power_w)) {
    const double pv_w = Known(in.pv_power_w) ? in.pv_power_w : 0.0;
    const double grid_w = std::max(0.0, in.electric_power_w - pv_w);  // eq. 9.28
    energy_known_s_ += dt;
    kpis_.energy_kwh += KilowattHoursFromWattSeconds(in.electric_power_w * dt);
    kpis_.grid_energy_kwh += KilowattHoursFromWattSeconds(grid_w * dt);
    if (Known(in.price_dkk_per_kwh)) {
      kpis_.cost_dkk += in.price_dkk_per_kwh * KilowattHoursFromWattSeconds(grid_w * dt);
    }
  }
  if (Known(in.electric_power_w) && Known(in.pv_power_w) && Known(in.export_price_dkk_per_kwh)) {
    const double export_w = std::max(0.0, in.pv_power_w - in.electric_power_w);
    export_known_s_ += dt;
    kpis_.export_energy_kwh += KilowattHoursFromWattSeconds(export_w * dt);
    kpis_.export_income_dkk +=
        in.export_price_dkk_per_kwh * KilowattHoursFromWattSeconds(export_w * dt);
  }
  if (options_.thermostat_electric_w && Known(in.electric_power_w) &&
      Known(in.ambient_temperature_k)) {
    double mean_reference_k = 0.0;
    bool references_known = !weights_.empty();
    for (size_t i = 0; i < weights_.size(); ++i) {
      references_known = references_known && Known(r[i]);
      if (Known(r[i])) mean_reference_k += weights_[i] * r[i];
    }
    if (references_known) {
      const double electric_w = options_.thermostat_electric_w(
          in.start_time_s, mean_reference_k, in.ambient_temperature_k,
          Known(in.solar_intensity) ? in.solar_intensity : 0.0);
      const double pv_w = Known(in.pv_power_w) ? in.pv_power_w : 0.0;
      const double estimate_grid_w = std::max(0.0, electric_w - pv_w);  // eq. 9.28
      const double grid_w = std::max(0.0, in.electric_power_w - pv_w);
      estimate_known_s_ += dt;
      kpis_.thermostat_estimate_energy_kwh += KilowattHoursFromWattSeconds(electric_w * dt);
      kpis_.thermostat_estimate_grid_energy_kwh +=
          KilowattHoursFromWattSeconds(estimate_grid_w * dt);
      if (Known(in.price_dkk_per_kwh)) {
        kpis_.thermostat_estimate_cost_dkk +=
            in.price_dkk_per_kwh * KilowattHoursFromWattSeconds(estimate_grid_w * dt);
        kpis_.cost_while_estimated_dkk +=
            in.price_dkk_per_kwh * KilowattHoursFromWattSeconds(grid_w * dt);
      }
    }
  }
  if (Known(in.pv_power_w)) {
    kpis_.pv_kwh += KilowattHoursFromWattSeconds(in.pv_power_w * dt);
    pv_known_s_ += dt;
  }
  if (Known(in.heat_power_w)) {
    kpis_.heat_kwh += KilowattHoursFromWattSeconds(in.heat_power_w * dt);
    heat_known_s_ += dt;
  }
}

void KpiAccumulator::AddControlStep(bool fallback, double step_ms, bool commanded_start) {
  ++kpis_.control_steps;
  if (fallback) ++kpis_.fallback_steps;
  if (commanded_start) ++kpis_.commanded_starts;
  step_ms_.push_back(step_ms);
}

Kpis KpiAccumulator::Finish() const {
  Kpis k = kpis_;
  k.band_k = options_.band_k;
  k.band_cold_k = options_.ColdK();
  k.band_warm_k = options_.WarmK();
  for (size_t i = 0; i < weights_.size(); ++i) {
    k.mean_error_k_per_room.push_back(error_known_s_[i] > 0.0 ? error_ks_[i] / error_known_s_[i]
                                                              : 0.0);
    const double cold_kh = cold_ks_[i] / kSecondsPerHour, warm_kh = warm_ks_[i] / kSecondsPerHour;
    k.discomfort_cold_kh_per_room.push_back(cold_kh);
    k.discomfort_warm_kh_per_room.push_back(warm_kh);
    k.discomfort_kh_per_room.push_back(cold_kh + warm_kh);
    k.discomfort_kh += cold_kh + warm_kh;
    k.discomfort_cold_kh += cold_kh;
    k.discomfort_warm_kh += warm_kh;
    if (k.worst_room < 0 || cold_kh + warm_kh > k.discomfort_kh_worst_room) {
      k.discomfort_kh_worst_room = cold_kh + warm_kh;
      k.worst_room = static_cast<int>(i);
    }
  }
  if (!weights_.empty()) {
    k.discomfort_kh_mean_room = k.discomfort_kh / static_cast<double>(weights_.size());
  }
  k.comfort_rms_k = room_known_s_ > 0.0 ? std::sqrt(room_squared_k2s_ / room_known_s_) : 0.0;
  k.comfort_rms_mean_k = mean_known_s_ > 0.0 ? std::sqrt(mean_squared_k2s_ / mean_known_s_) : 0.0;
  k.hours = time_s_ / kSecondsPerHour;
  k.room_known_hours = room_known_s_ / kSecondsPerHour;
  k.energy_known_hours = energy_known_s_ / kSecondsPerHour;
  k.heat_known_hours = heat_known_s_ / kSecondsPerHour;
  k.pv_known_hours = pv_known_s_ / kSecondsPerHour;
  k.thermostat_estimate_known_hours = estimate_known_s_ / kSecondsPerHour;
  k.export_known_hours = export_known_s_ / kSecondsPerHour;
  k.step_ms_median = NearestRankPercentile(step_ms_, 0.5);
  k.step_ms_p99 = NearestRankPercentile(step_ms_, 0.99);
  k.step_ms_max = step_ms_.empty() ? 0.0 : *std::max_element(step_ms_.begin(), step_ms_.end());
  return k;
}

void AccumulateHistory(const KpiHistory& h, int64_t from_s, int64_t to_s,
                       KpiAccumulator* accumulator) {
  if (to_s <= from_s) return;
  const size_t rooms = h.room_temperature_k.size();
  std::vector<int64_t> cuts = {from_s, to_s};
  for (size_t i = 0; i < rooms; ++i) {
    AddChangePoints(h.room_temperature_k[i], h.hold_max_s, from_s, to_s, &cuts);
    AddChangePoints(h.reference_k[i], h.reference_hold_max_s, from_s, to_s, &cuts);
  }
  for (const HeldSeries* s : {&h.electric_power_w, &h.pv_power_w, &h.heat_power_w}) {
    AddChangePoints(*s, h.hold_max_s, from_s, to_s, &cuts);
  }
  AddChangePoints(h.price_dkk_per_kwh, h.price_hold_max_s, from_s, to_s, &cuts);
  AddChangePoints(h.export_price_dkk_per_kwh, h.price_hold_max_s, from_s, to_s, &cuts);
  for (const HeldSeries* s : {&h.ambient_temperature_k, &h.solar_intensity}) {
    AddChangePoints(*s, h.hold_max_s, from_s, to_s, &cuts);
  }
  for (const HeldSeries* s : {&h.forecast_ambient_temperature_k, &h.forecast_solar_intensity}) {
    AddChangePoints(*s, h.weather_forecast_hold_max_s, from_s, to_s, &cuts);
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());

  std::vector<HeldCursor> temperature, reference;
  for (size_t i = 0; i < rooms; ++i) {
    temperature.emplace_back(h.room_temperature_k[i], h.hold_max_s);
    reference.emplace_back(h.reference_k[i], h.reference_hold_max_s);
  }
  const HeldSeries& e = h.electric_power_w;
  for (size_t i = 1; i < e.time_s.size(); ++i) {
    if (e.time_s[i] < from_s || e.time_s[i] >= to_s) continue;
    if (e.value[i - 1] <= h.compressor_on_threshold_w && e.value[i] > h.compressor_on_threshold_w) {
      accumulator->AddCompressorStart();
    }
  }
  HeldCursor electric(h.electric_power_w, h.hold_max_s), pv(h.pv_power_w, h.hold_max_s),
      heat(h.heat_power_w, h.hold_max_s), price(h.price_dkk_per_kwh, h.price_hold_max_s),
      export_price(h.export_price_dkk_per_kwh, h.price_hold_max_s);
  HeldCursor ambient(h.ambient_temperature_k, h.hold_max_s),
      ambient_forecast(h.forecast_ambient_temperature_k, h.weather_forecast_hold_max_s),
      solar(h.solar_intensity, h.hold_max_s),
      solar_forecast(h.forecast_solar_intensity, h.weather_forecast_hold_max_s);
  // The measured value where there is one, else the forecast's.
  auto measured_or_forecast = [](HeldCursor& measured, HeldCursor& forecast, int64_t t) {
    const double v = measured.At(t);
    return Known(v) ? v : forecast.At(t);
  };
  std::vector<double> t_k(rooms), r_k(rooms);
  for (size_t c = 0; c + 1 < cuts.size(); ++c) {
    const int64_t t = cuts[c];
    for (size_t i = 0; i < rooms; ++i) {
      t_k[i] = temperature[i].At(t);
      r_k[i] = reference[i].At(t);
    }
    KpiInterval in{static_cast<double>(cuts[c + 1] - t),
                   &t_k,
                   &r_k,
                   electric.At(t),
                   pv.At(t),
                   heat.At(t),
                   price.At(t)};
    in.start_time_s = t;
    in.export_price_dkk_per_kwh = export_price.At(t);
    in.ambient_temperature_k = measured_or_forecast(ambient, ambient_forecast, t);
    in.solar_intensity = measured_or_forecast(solar, solar_forecast, t);
    accumulator->AddInterval(in);
  }
}

}  // namespace heatmpc
