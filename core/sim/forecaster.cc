#include "core/sim/forecaster.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/common/time.h"

namespace heatmpc {

int64_t Forecaster::PricesKnownUntilS(int64_t time_s, int publication_hour_utc) {
  constexpr int64_t kCetOffsetS = 3600;
  // Start (UTC) of the CET delivery day that contains time_s.
  const int64_t cet_s = time_s + kCetOffsetS;
  const int64_t day_start_cet =
      cet_s - ((cet_s % kSecondsPerDay) + kSecondsPerDay) % kSecondsPerDay;
  const int64_t day_start_utc = day_start_cet - kCetOffsetS;
  const int64_t day_end_utc = day_start_utc + kSecondsPerDay;
  // Next day's prices appear at publication_hour_utc on this delivery day's calendar date.
  const int64_t publication_s = day_start_cet + publication_hour_utc * 3600;
  return time_s >= publication_s ? day_end_utc + kSecondsPerDay : day_end_utc;
}

const Forecasts& Forecaster::At(int64_t time_s) {
  const int64_t hour_s = FloorToMultiple(time_s, 3600);
  if (hour_s == issued_hour_s_) return current_;
  issued_hour_s_ = hour_s;
  current_ = Forecasts();
  current_.issued_at_s = hour_s;

  std::mt19937_64 rng(options_.seed * 0x9E3779B97F4A7C15ULL ^ static_cast<uint64_t>(hour_s));
  std::normal_distribution<double> normal(0.0, 1.0);
  const double t_step = options_.temperature_error_k_at_24h / std::sqrt(24.0);
  const double g_step = options_.irradiance_relative_error_at_24h / std::sqrt(24.0);
  double t_error_k = 0.0, g_error = 0.0;
  const int64_t data_end_s = scenario_.weather.empty() ? hour_s : scenario_.weather.back().time_s;
  for (int k = 0; k <= options_.horizon_h; ++k) {
    const int64_t t = hour_s + static_cast<int64_t>(k) * 3600;
    if (t > data_end_s) break;
    const WeatherPoint truth = WeatherAt(scenario_.weather, t);
    if (k > 0 && !options_.perfect) {
      t_error_k += t_step * normal(rng);
      g_error = std::max(-1.0, g_error + g_step * normal(rng));
    }
    const double ghi = std::max(0.0, truth.solar_irradiance_w_m2 * (1.0 + g_error));
    current_.weather.push_back({t, truth.outdoor_temperature_k + t_error_k, ghi});
    const double pv = scenario_.pv.empty() ? solar_.pv_area_m2 * solar_.pv_efficiency * ghi
                                           : std::max(0.0, PvAt(scenario_.pv, t) * (1.0 + g_error));
    current_.pv.push_back({t, pv});
  }
  const int64_t known_until = PricesKnownUntilS(time_s, options_.publication_hour_utc);
  for (const PricePoint& p : scenario_.prices) {
    if (p.time_s + 3600 <= hour_s) continue;
    if (p.time_s >= known_until) break;
    current_.prices.push_back(p);
  }
  return current_;
}

}  // namespace heatmpc
