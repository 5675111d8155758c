#include "core/control/internal/forecast_profile.h"

#include <algorithm>
#include <climits>

#include "core/forecast/price_forecaster.h"
#include "core/signals/reference_schedule.h"

namespace heatmpc {
namespace {

constexpr int64_t kDayS = 86400;

// Value at t inside [front, back] of the series.
double Inside(const std::vector<std::pair<int64_t, double>>& s, int64_t t, bool step_hold) {
  auto upper =
      std::upper_bound(s.begin(), s.end(), t, [](int64_t v, const auto& p) { return v < p.first; });
  if (upper == s.begin()) return s.front().second;
  auto lower = std::prev(upper);
  if (step_hold || upper == s.end() || lower->first == t) return lower->second;
  const double w = static_cast<double>(t - lower->first) / (upper->first - lower->first);
  return lower->second + w * (upper->second - lower->second);
}

}  // namespace

Profile SampleSeries(const std::vector<std::pair<int64_t, double>>& series,
                     const std::vector<int64_t>& times_s, bool step_hold, double fallback,
                     DayBack day_back) {
  auto a_day_before = [day_back](int64_t t) {
    return day_back == DayBack::kUtc ? t - kDayS : ShiftCopenhagenDays(t, -1);
  };
  Profile out;
  out.values.reserve(times_s.size());
  for (int64_t t : times_s) {
    if (series.empty()) {
      out.values.push_back(fallback);
      ++out.extended;
      continue;
    }
    // A held value (a price) lasts until the next point; the last one for the series' own
    // period (the spacing of its last two points: an hour, or 15 minutes since the Nordic
    // day-ahead market cleared in quarter-hours), an hour when there is only one.
    const int64_t period_s =
        series.size() >= 2 ? series.back().first - series[series.size() - 2].first : 3600;
    const int64_t covered_until = series.back().first + (step_hold ? period_s : 0);
    if (t < covered_until || t <= series.back().first) {
      out.values.push_back(Inside(series, t, step_hold));
      continue;
    }
    ++out.extended;
    int64_t earlier = t;
    while (earlier >= covered_until) earlier = a_day_before(earlier);
    out.values.push_back(earlier >= series.front().first ? Inside(series, earlier, step_hold)
                                                         : series.back().second);
  }
  return out;
}

WeatherProfile SampleWeather(const Forecasts& f, const std::vector<int64_t>& times_s,
                             double fallback_ambient_k) {
  std::vector<std::pair<int64_t, double>> temperature, irradiance;
  for (const WeatherPoint& p : f.weather) {
    temperature.emplace_back(p.time_s, p.outdoor_temperature_k);
    irradiance.emplace_back(p.time_s, p.solar_irradiance_w_m2);
  }
  return {SampleSeries(temperature, times_s, false, fallback_ambient_k),
          SampleSeries(irradiance, times_s, false, 0.0)};
}

Profile SamplePrices(const Forecasts& f, const std::vector<int64_t>& times_s, int64_t step_s) {
  std::vector<std::pair<int64_t, double>> prices;
  for (const PricePoint& p : f.prices) prices.emplace_back(p.time_s, p.price_dkk_per_kwh);
  // The mean price over each step [t, t + step_s), at the prices' own resolution: sampled
  // every 5 minutes, which is exact for hourly and quarter-hourly prices (their points fall
  // on 5-minute boundaries). Without any price a flat price makes the plan about comfort.
  constexpr int64_t kSubS = 300;
  const int64_t subs = std::max<int64_t>(1, step_s / kSubS);
  std::vector<int64_t> fine;
  fine.reserve(times_s.size() * subs);
  for (int64_t t : times_s) {
    for (int64_t k = 0; k < subs; ++k) fine.push_back(t + k * kSubS);
  }
  const Profile sampled =
      SampleSeries(prices, fine, true, kFlatPriceDkkPerKwh, DayBack::kCopenhagen);
  // Known until the end of the last point's period (see SampleSeries).
  const int64_t covered_until =
      prices.empty()
          ? INT64_MIN
          : prices.back().first +
                (prices.size() >= 2 ? prices.back().first - prices[prices.size() - 2].first : 3600);
  Profile out;
  for (size_t j = 0; j < times_s.size(); ++j) {
    double sum = 0.0;
    for (int64_t k = 0; k < subs; ++k) sum += sampled.values[j * subs + k];
    out.values.push_back(sum / static_cast<double>(subs));
    // A step counts as extended when any part of it lies beyond the prices known.
    if (times_s[j] + step_s > covered_until) ++out.extended;
  }
  return out;
}

Profile SamplePricesForecast(const Forecasts& f, const std::vector<int64_t>& times_s,
                             int64_t step_s) {
  Profile out = SamplePrices(f, times_s, step_s);
  if (out.extended == 0 || f.prices.empty()) return out;
  // The steps that reach past the known prices, sampled as SamplePrices does (5 minutes);
  // the forecaster gives the known price for a time inside the history.
  const int64_t known_until_s = KnownUntilS(f.prices);
  constexpr int64_t kSubS = 300;
  const int64_t subs = std::max<int64_t>(1, step_s / kSubS);
  std::vector<size_t> steps;
  std::vector<int64_t> fine;
  for (size_t j = 0; j < times_s.size(); ++j) {
    if (times_s[j] + step_s <= known_until_s || times_s[j] < f.prices.front().time_s) continue;
    steps.push_back(j);
    for (int64_t k = 0; k < subs; ++k) fine.push_back(times_s[j] + k * kSubS);
  }
  StatusOr<std::vector<double>> forecast = ForecastPrices(f.prices, fine);
  // Prices the forecaster refuses (not ascending, not finite) keep the same hour a day
  // earlier, as without it.
  if (!forecast.ok()) return out;
  for (size_t s = 0; s < steps.size(); ++s) {
    double sum = 0.0;
    for (int64_t k = 0; k < subs; ++k)
      sum += (*forecast)[static_cast<size_t>(static_cast<int64_t>(s) * subs + k)];
    out.values[steps[s]] = sum / static_cast<double>(subs);
  }
  return out;
}

Profile SamplePv(const Forecasts& f, const std::vector<int64_t>& times_s,
                 const std::vector<double>& irradiance_w_m2, double pv_area_m2,
                 double pv_efficiency) {
  if (f.pv.empty()) {
    Profile out;
    for (double g : irradiance_w_m2) out.values.push_back(pv_efficiency * pv_area_m2 * g);
    return out;
  }
  std::vector<std::pair<int64_t, double>> pv;
  for (const PvPoint& p : f.pv) pv.emplace_back(p.time_s, p.pv_power_w);
  return SampleSeries(pv, times_s, false, 0.0);
}

}  // namespace heatmpc
