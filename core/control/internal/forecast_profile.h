#pragma once
// Turning the forecasts a client sent into the regular series an MPC needs, extending
// what is missing (docs/closed-loop.md, "When things go wrong": never refuse to control).
//
// Extension rule, for a time t after the last point: the value at the same time a day
// earlier if that is known (prices and sunshine follow the day), else the last value
// (persistence). Before the first point the first value holds. Weather and PV are
// interpolated linearly between points; prices hold until the next point (the last one for
// the series' own period).

#include <cstdint>
#include <string>
#include <vector>

#include "core/signals/signals.h"

namespace heatmpc {

struct Profile {
  std::vector<double> values;
  // Number of requested times that had to be extended beyond the data (0 = all covered).
  int extended = 0;
};

// How a time past the data steps back to one that has it: a whole day of UTC (weather,
// which follows the sun), or the same Copenhagen wall-clock time the day before (prices:
// the market and the tariffs run by the Danish local hour, so on the days the clock
// changes "the same hour yesterday" is 23 or 25 hours back).
enum class DayBack { kUtc, kCopenhagen };

// series: (time_s, value) sorted by time. step_hold: true for prices (piecewise constant).
Profile SampleSeries(const std::vector<std::pair<int64_t, double>>& series,
                     const std::vector<int64_t>& times_s, bool step_hold, double fallback,
                     DayBack day_back = DayBack::kUtc);

struct WeatherProfile {
  Profile ambient_temperature_k;
  Profile solar_irradiance_w_m2;
};
WeatherProfile SampleWeather(const Forecasts& forecasts, const std::vector<int64_t>& times_s,
                             double fallback_ambient_k);
// The price used when none is known at all, DKK/kWh (said in the step's notes).
inline constexpr double kFlatPriceDkkPerKwh = 1.0;
// The mean price over each step [t, t + step_s) at the prices' own resolution (hourly or
// quarter-hourly points both work).
Profile SamplePrices(const Forecasts& forecasts, const std::vector<int64_t>& times_s,
                     int64_t step_s);
// SamplePrices with the hours past the published prices from the price forecaster
// (core/forecast/price_forecaster.h) instead of the same hour a day earlier; `extended`
// counts the same steps. The forecaster's inputs are the prices the client sent, which
// may reach back weeks (the hour-of-week profile) or only cover today and tomorrow.
Profile SamplePricesForecast(const Forecasts& forecasts, const std::vector<int64_t>& times_s,
                             int64_t step_s);
// PV power; without a PV forecast, P_pv = eta * A * G from the irradiance (docs/model-notes.md).
Profile SamplePv(const Forecasts& forecasts, const std::vector<int64_t>& times_s,
                 const std::vector<double>& irradiance_w_m2, double pv_area_m2,
                 double pv_efficiency);

}  // namespace heatmpc
