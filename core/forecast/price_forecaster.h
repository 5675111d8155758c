#pragma once
// Day-ahead spot prices past the published day (issue 29, item 2; docs/prices.md).
//
// The day-ahead market publishes the next day's prices around 13:00 CET, so at a planning
// instant the known prices end at local midnight of today or of tomorrow (12-36 h ahead),
// while the plan wants 36-48 h. This module forecasts the hours after the last published one
// from the price history alone (no weather, no fuel prices), and offers the two naive
// methods it is measured against (`heatmpc bench price-forecast`).
//
// The forecast for a time t past the known prices, all prices in DKK/kWh:
//
//   f(t) = R + a_b * (D(t) - R) + b_b * (P(t) - M) + c_b * (M - R)
//
//   R     the recent level: the mean price over the last `recent_level_s` known (24 h: the
//         last published day, the freshest information about the level);
//   D(t)  the last published day's price at t's local time of day (Europe/Copenhagen);
//   P(t)  the hour-of-week profile: the mean of the prices at t's local weekday and time
//         1..`profile_weeks` weeks earlier (those known);
//   M     the mean price over the same `profile_weeks` weeks before the known end;
//   a, b, c the weights of t's lead band b = floor((t - known_until) / band_s): how much of
//         the last day's intraday shape, of the weekly shape, and how far the level shrinks
//         from the last day toward the weeks' mean (c grows with lead: the level reverts).
//
// The weights are least-squares fits on training months only (FitPriceBlendWeights; the
// defaults below are what `heatmpc bench price-forecast` fits on DK2 Oct 2020-Mar 2021 and
// Dec 2021-Feb 2022). With less than a week of history P = D and M = R; with less than a
// day D falls back to the last known price. Times inside the history get the known price,
// so a whole planning horizon can be passed.
//
// A price point holds from its time_s until the next point, at most one hour (longer gaps
// are missing data); the last one for the history's own period (the spacing of its last
// two points, an hour when there is only one), as core/control/forecast_profile.cc does.
// Quarter-hourly prices work the same way.
//
// Errors: InvalidArgument naming the field ("history/3/time_s", "times_s/2",
// "profile_weeks") when the history is empty, not strictly ascending or not finite, when
// the times are not strictly ascending or lie before the history's first point, or when
// the options are invalid. Never NaN for valid input.
//
// Thread-safety: free functions without shared state.

#include <cstdint>
#include <vector>

#include "core/common/problems.h"
#include "core/common/status.h"
#include "core/signals/signals.h"

namespace heatmpc {

// The weights of one lead band (see the equation above); dimensionless.
struct PriceBlendWeights {
  double last_day_shape = 0.0;   // a: weight of D(t) - R
  double weekly_shape = 0.0;     // b: weight of P(t) - M
  double level_reversion = 0.0;  // c: weight of M - R
};

struct PriceForecasterOptions {
  // Weeks of history in the hour-of-week profile and its mean M. Four: enough weeks to
  // average out one odd day, few enough to follow the season; chosen before any fit, not
  // tuned.
  int profile_weeks = 4;
  // Length of the recent level R, s. 24 h: the last published day.
  int64_t recent_level_s = 86400;
  // Width of one lead band, s, from the end of the known prices. 12 h: the night/morning
  // and afternoon/evening halves of a local day get their own weights (a forecast starts
  // at local midnight, since prices are published by whole days).
  int64_t band_s = 12 * 3600;
  // One entry per band, nearest first; leads past the last band use the last entry.
  // Fitted by `heatmpc bench price-forecast` on the training months (docs/prices.md).
  std::vector<PriceBlendWeights> band_weights = {
      {0.040, 0.622, 0.219},  // 0-12 h past the last published hour
      {0.538, 0.255, 0.493},  // 12-24 h
      {0.069, 0.625, 0.602},  // 24-36 h
      {0.207, 0.355, 0.711},  // 36-48 h and beyond
  };

  // Every problem, each naming the option; empty when valid.
  FieldProblems Validate() const;
};

// The terms of the equation above at one time; for the fit and for inspection.
struct PriceForecastTerms {
  int64_t lead_s = 0;  // t - known_until_s; < 0 for a known time
  bool known = false;  // t lies inside the history: forecast = known price
  double known_dkk_per_kwh = 0.0;
  double recent_level_dkk_per_kwh = 0.0;    // R
  double last_day_dkk_per_kwh = 0.0;        // D(t)
  double weekly_profile_dkk_per_kwh = 0.0;  // P(t)
  double weeks_mean_dkk_per_kwh = 0.0;      // M
};

// The end of the known prices: the last point's time plus the history's period, UTC s.
// Precondition: history not empty.
int64_t KnownUntilS(const std::vector<PricePoint>& history);

// The terms for each time of times_s (strictly ascending, UTC s, at or after the history's
// first point). history: ascending, the prices known at the planning instant.
StatusOr<std::vector<PriceForecastTerms>> PriceForecastTermsAt(
    const std::vector<PricePoint>& history, const std::vector<int64_t>& times_s,
    const PriceForecasterOptions& options = {});

// f(t) for one set of terms (the known price for a known time).
double BlendPrice(const PriceForecastTerms& terms, const PriceForecasterOptions& options);

// The forecast price at each time of times_s, DKK/kWh (the method above).
StatusOr<std::vector<double>> ForecastPrices(const std::vector<PricePoint>& history,
                                             const std::vector<int64_t>& times_s,
                                             const PriceForecasterOptions& options = {});

// Least-squares weights per lead band (options.band_s; as many bands as
// options.band_weights has entries) from terms of forecast times and the prices that then
// came, DKK/kWh. Known times are ignored. InvalidArgument when the two sizes differ or the
// options are invalid; FailedPrecondition naming the band ("band_weights/2") when a band
// has too few or degenerate samples.
StatusOr<std::vector<PriceBlendWeights>> FitPriceBlendWeights(
    const std::vector<PriceForecastTerms>& terms, const std::vector<double>& actual_dkk_per_kwh,
    const PriceForecasterOptions& options = {});

// Naive method 1, what the planner does today (forecast_profile.cc): the last published
// day repeated, i.e. the price 24 h earlier (in UTC), stepping back by 24 h until known.
StatusOr<std::vector<double>> SameHourYesterdayPrices(const std::vector<PricePoint>& history,
                                                      const std::vector<int64_t>& times_s);

// Naive method 2: the price at the same local weekday and time a week earlier (stepping
// back by weeks until known; the last known price when none is).
StatusOr<std::vector<double>> SameHourLastWeekPrices(const std::vector<PricePoint>& history,
                                                     const std::vector<int64_t>& times_s);

}  // namespace heatmpc
