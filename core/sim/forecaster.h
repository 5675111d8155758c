#pragma once
// Forecasts as a controller would receive them in a real house, made from a scenario's
// true series:
// - Weather: issued every hour for horizon_h hourly points from the issue hour. The
//   temperature error is a random walk in lead time (std temperature_error_k_at_24h *
//   sqrt(lead/24 h)); the irradiance error is multiplicative, G (1 + e) with e a random
//   walk of std irradiance_relative_error_at_24h at 24 h, floored at -1 (G >= 0). Each
//   issue draws its own errors from (seed, issue hour), so a forecast is repeatable and
//   successive forecasts disagree as real ones do.
// - Prices: day-ahead prices are known only as far as published: the next Danish
//   delivery day (CET, 00-24 local = 23-23 UTC) becomes known at publication_hour_utc
//   (12:00 UTC) of the day before; never beyond the scenario's data.
// - PV: the scenario's PV series with the irradiance error, or, without one,
//   pv_area_m2 * pv_efficiency * forecast GHI.
//
// Thread-safety: one thread at a time (caches the current issue).

#include <climits>
#include <cstdint>

#include "core/house/house.h"
#include "core/scenario/scenario.h"
#include "core/signals/signals.h"

namespace heatmpc {

struct ForecastOptions {
  uint64_t seed = 1;
  int horizon_h = 48;                             // weather and PV points per issue
  double temperature_error_k_at_24h = 1.5;        // std, typical day-1 2 m temperature error
  double irradiance_relative_error_at_24h = 0.4;  // std of the relative GHI error at 24 h
  int publication_hour_utc = 12;                  // next day's spot prices known from here
  bool perfect = false;                           // thesis setting: the true future
};

class Forecaster {
 public:
  Forecaster(const Scenario& scenario, const SolarConfig& solar, const ForecastOptions& options)
      : scenario_(scenario), solar_(solar), options_(options) {}

  // The forecasts known at time_s (issued at the start of that hour).
  const Forecasts& At(int64_t time_s);

  // The last hour (exclusive end, UTC s) whose price is published at time_s.
  static int64_t PricesKnownUntilS(int64_t time_s, int publication_hour_utc);

 private:
  const Scenario& scenario_;
  SolarConfig solar_;
  ForecastOptions options_;
  int64_t issued_hour_s_ = INT64_MIN;
  Forecasts current_;
};

}  // namespace heatmpc
