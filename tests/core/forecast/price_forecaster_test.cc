#include "core/forecast/price_forecaster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "core/common/time.h"
#include "core/signals/reference_schedule.h"

namespace heatmpc {
namespace {

constexpr int64_t kHourS = 3600;
constexpr int64_t kDayS = 86400;
// Monday 2024-01-01 00:00 in Copenhagen (CET), as UTC.
const int64_t kMondayLocalMidnight = UnixSecondsFromUtc({2023, 12, 31, 23, 0, 0});

// Hourly prices from a function of UTC time over [from_s, to_s).
std::vector<PricePoint> Hourly(int64_t from_s, int64_t to_s,
                               const std::function<double(int64_t)>& price) {
  std::vector<PricePoint> out;
  for (int64_t t = from_s; t < to_s; t += kHourS) out.push_back({t, price(t)});
  return out;
}

std::vector<int64_t> HoursFrom(int64_t from_s, int hours) {
  std::vector<int64_t> out;
  for (int k = 0; k < hours; ++k) out.push_back(from_s + k * kHourS);
  return out;
}

// A clean weekly pattern in Copenhagen time: higher every weekday, rising through the day.
double WeeklyPattern(int64_t t) {
  const int64_t local_s = t + CopenhagenUtcOffsetS(t);
  const int64_t day = FloorToMultiple(local_s, kDayS) / kDayS;
  const int weekday = static_cast<int>((day + 3) % 7);  // 0 = Monday
  const int hour = static_cast<int>((local_s - day * kDayS) / kHourS);
  return 0.5 + 0.3 * weekday + 0.05 * hour;
}

PriceForecasterOptions PureWeeklyProfile() {
  PriceForecasterOptions o;
  o.band_weights = {{0.0, 1.0, 1.0}};
  return o;
}

TEST(PriceForecaster, FlatPricesAreForecastFlat) {
  const std::vector<PricePoint> history =
      Hourly(kMondayLocalMidnight, kMondayLocalMidnight + 35 * kDayS, [](int64_t) { return 0.8; });
  StatusOr<std::vector<double>> f = ForecastPrices(history, HoursFrom(KnownUntilS(history), 72));
  ASSERT_TRUE(f.ok()) << f.status().message();
  for (double p : *f) EXPECT_NEAR(p, 0.8, 1e-12);
}

TEST(PriceForecaster, CleanWeeklyPatternIsForecastExactlyByTheWeeklyProfile) {
  const std::vector<PricePoint> history =
      Hourly(kMondayLocalMidnight, kMondayLocalMidnight + 30 * kDayS, WeeklyPattern);
  const std::vector<int64_t> times = HoursFrom(KnownUntilS(history), 48);
  StatusOr<std::vector<double>> f = ForecastPrices(history, times, PureWeeklyProfile());
  ASSERT_TRUE(f.ok()) << f.status().message();
  for (size_t k = 0; k < times.size(); ++k) EXPECT_NEAR((*f)[k], WeeklyPattern(times[k]), 1e-12);
}

TEST(PriceForecaster, WeeklyProfileFollowsLocalTimeAcrossTheSpringChange) {
  // Summer time starts 2024-03-31; the known prices end on 2 April, local midnight.
  const int64_t from = UnixSecondsFromUtc({2024, 2, 25, 23, 0, 0});
  const int64_t to = UnixSecondsFromUtc({2024, 4, 1, 22, 0, 0});
  const std::vector<PricePoint> history = Hourly(from, to, WeeklyPattern);
  const std::vector<int64_t> times = HoursFrom(KnownUntilS(history), 48);
  StatusOr<std::vector<double>> f = ForecastPrices(history, times, PureWeeklyProfile());
  ASSERT_TRUE(f.ok()) << f.status().message();
  for (size_t k = 0; k < times.size(); ++k) EXPECT_NEAR((*f)[k], WeeklyPattern(times[k]), 1e-12);
}

TEST(PriceForecaster, FitOnACleanWeeklyPatternRecoversTheWeeklyProfile) {
  const std::vector<PricePoint> all =
      Hourly(kMondayLocalMidnight, kMondayLocalMidnight + 60 * kDayS, WeeklyPattern);
  std::vector<PriceForecastTerms> terms;
  std::vector<double> actual;
  for (int day = 29; day < 57; ++day) {
    const std::vector<PricePoint> history(all.begin(), all.begin() + day * 24);
    const std::vector<int64_t> times = HoursFrom(KnownUntilS(history), 48);
    StatusOr<std::vector<PriceForecastTerms>> t = PriceForecastTermsAt(history, times);
    ASSERT_TRUE(t.ok()) << t.status().message();
    terms.insert(terms.end(), t->begin(), t->end());
    for (int64_t time : times) actual.push_back(WeeklyPattern(time));
  }
  StatusOr<std::vector<PriceBlendWeights>> w = FitPriceBlendWeights(terms, actual);
  ASSERT_TRUE(w.ok()) << w.status().message();
  ASSERT_EQ(w->size(), 4u);
  for (const PriceBlendWeights& band : *w) {
    EXPECT_NEAR(band.last_day_shape, 0.0, 1e-6);
    EXPECT_NEAR(band.weekly_shape, 1.0, 1e-6);
    EXPECT_NEAR(band.level_reversion, 1.0, 1e-6);
  }
}

TEST(PriceForecaster, FollowsARecentLevelShiftWhereTheWeeklyBaselineDoesNot) {
  // 26 days at 0.5 DKK/kWh, then the last two published days at 1.5.
  const int64_t shift = kMondayLocalMidnight + 26 * kDayS;
  const std::vector<PricePoint> history = Hourly(kMondayLocalMidnight, shift + 2 * kDayS,
                                                 [&](int64_t t) { return t < shift ? 0.5 : 1.5; });
  const std::vector<int64_t> times = HoursFrom(KnownUntilS(history), 48);
  StatusOr<std::vector<double>> f = ForecastPrices(history, times);
  StatusOr<std::vector<double>> week = SameHourLastWeekPrices(history, times);
  ASSERT_TRUE(f.ok() && week.ok());
  double first_day_mean = 0.0;
  for (int k = 0; k < 24; ++k) first_day_mean += (*f)[k] / 24.0;
  EXPECT_GT(first_day_mean, 1.0);  // nearer the new level than the old one
  for (size_t k = 0; k < times.size(); ++k) {
    EXPECT_GT((*f)[k], 0.5 + 0.2);
    EXPECT_LE((*f)[k], 1.5 + 1e-12);
    EXPECT_DOUBLE_EQ((*week)[k], 0.5);
  }
}

TEST(PriceForecaster, FollowsAShiftOlderThanTheProfileWindowExactly) {
  const int64_t shift = kMondayLocalMidnight + 7 * kDayS;
  const std::vector<PricePoint> history = Hourly(kMondayLocalMidnight, shift + 30 * kDayS,
                                                 [&](int64_t t) { return t < shift ? 0.5 : 1.5; });
  StatusOr<std::vector<double>> f = ForecastPrices(history, HoursFrom(KnownUntilS(history), 48));
  ASSERT_TRUE(f.ok());
  for (double p : *f) EXPECT_NEAR(p, 1.5, 1e-12);
}

TEST(PriceForecaster, KnownTimesGetTheKnownPrice) {
  const std::vector<PricePoint> history =
      Hourly(kMondayLocalMidnight, kMondayLocalMidnight + 10 * kDayS, WeeklyPattern);
  const std::vector<int64_t> times = {history[5].time_s, history[5].time_s + 1800,
                                      history.back().time_s};
  StatusOr<std::vector<double>> f = ForecastPrices(history, times);
  ASSERT_TRUE(f.ok());
  EXPECT_EQ((*f)[0], history[5].price_dkk_per_kwh);
  EXPECT_EQ((*f)[1], history[5].price_dkk_per_kwh);  // a price holds for its hour
  EXPECT_EQ((*f)[2], history.back().price_dkk_per_kwh);
}

TEST(PriceForecaster, NeverNanOnShortGappyOrQuarterHourlyHistories) {
  std::mt19937_64 rng(29);
  std::normal_distribution<double> noise(0.0, 0.4);
  std::vector<std::vector<PricePoint>> histories;
  histories.push_back({{kMondayLocalMidnight, 0.7}});  // one point
  histories.push_back(Hourly(kMondayLocalMidnight, kMondayLocalMidnight + 5 * kHourS,
                             [&](int64_t) { return noise(rng); }));
  std::vector<PricePoint> gappy = Hourly(kMondayLocalMidnight, kMondayLocalMidnight + 40 * kDayS,
                                         [&](int64_t) { return noise(rng); });
  gappy.erase(gappy.begin() + 100, gappy.begin() + 400);  // 300 hours missing
  gappy.erase(gappy.end() - 30, gappy.end() - 10);        // a gap in the last two days
  histories.push_back(gappy);
  std::vector<PricePoint> quarter;
  for (int64_t t = kMondayLocalMidnight; t < kMondayLocalMidnight + 20 * kDayS; t += 900) {
    quarter.push_back({t, noise(rng)});
  }
  histories.push_back(quarter);
  for (const std::vector<PricePoint>& history : histories) {
    std::vector<int64_t> times;
    for (int64_t t = history.front().time_s; t < KnownUntilS(history) + 10 * kDayS; t += 900) {
      times.push_back(t);
    }
    for (auto method : {+[](const std::vector<PricePoint>&h, const std::vector<int64_t>&t) {
                          return ForecastPrices(h, t);
                        },
                        &SameHourYesterdayPrices, &SameHourLastWeekPrices}) {
      StatusOr<std::vector<double>> f = method(history, times);
      ASSERT_TRUE(f.ok()) << f.status().message();
      ASSERT_EQ(f->size(), times.size());
      for (double p : *f) ASSERT_TRUE(std::isfinite(p));
    }
  }
}

TEST(PriceForecaster, SameHourYesterdayRepeatsTheLastPublishedDay) {
  const std::vector<PricePoint> history =
      Hourly(kMondayLocalMidnight, kMondayLocalMidnight + 9 * kDayS, WeeklyPattern);
  const int64_t end = KnownUntilS(history);
  StatusOr<std::vector<double>> f = SameHourYesterdayPrices(history, HoursFrom(end, 48));
  ASSERT_TRUE(f.ok());
  for (int k = 0; k < 48; ++k) EXPECT_EQ((*f)[k], WeeklyPattern(end - kDayS + (k % 24) * kHourS));
}

TEST(PriceForecaster, SameHourLastWeekMatchesLocalTimeAcrossTheAutumnChange) {
  // Summer time ends 2024-10-27. 18:00 local on Wednesday 30 October (CET) is 17:00 UTC;
  // a week earlier, 18:00 local (CEST) is 16:00 UTC.
  const int64_t from = UnixSecondsFromUtc({2024, 10, 1, 0, 0, 0});
  const int64_t to = UnixSecondsFromUtc({2024, 10, 29, 23, 0, 0});
  auto utc_hour = [](int64_t t) { return static_cast<double>(UtcFromUnixSeconds(t).hour); };
  const std::vector<PricePoint> history = Hourly(from, to, utc_hour);
  StatusOr<std::vector<double>> f =
      SameHourLastWeekPrices(history, {UnixSecondsFromUtc({2024, 10, 30, 17, 0, 0})});
  ASSERT_TRUE(f.ok());
  EXPECT_EQ((*f)[0], 16.0);
}

TEST(PriceForecaster, InvalidInputNamesTheField) {
  const std::vector<PricePoint> history =
      Hourly(kMondayLocalMidnight, kMondayLocalMidnight + 3 * kDayS, WeeklyPattern);
  const std::vector<int64_t> times = HoursFrom(KnownUntilS(history), 4);
  auto field_of = [](const StatusOr<std::vector<double>>& f) {
    EXPECT_FALSE(f.ok());
    EXPECT_EQ(f.status().code(), StatusCode::kInvalidArgument);
    return f.status().field();
  };
  EXPECT_EQ(field_of(ForecastPrices({}, times)), "history");
  EXPECT_NE(ForecastPrices({}, times).status().message().find("history: is empty"),
            std::string::npos);

  std::vector<PricePoint> unsorted = history;
  std::swap(unsorted[2], unsorted[3]);
  EXPECT_EQ(field_of(ForecastPrices(unsorted, times)), "history/3/time_s");
  EXPECT_EQ(field_of(SameHourYesterdayPrices(unsorted, times)), "history/3/time_s");

  std::vector<PricePoint> not_finite = history;
  not_finite[0].price_dkk_per_kwh = NAN;
  EXPECT_EQ(field_of(ForecastPrices(not_finite, times)), "history/0/price_dkk_per_kwh");

  EXPECT_EQ(field_of(ForecastPrices(history, {times[1], times[0]})), "times_s/1");
  EXPECT_EQ(field_of(SameHourLastWeekPrices(history, {times[1], times[0]})), "times_s/1");
  EXPECT_EQ(field_of(ForecastPrices(history, {history.front().time_s - 1})), "times_s/0");

  PriceForecasterOptions options;
  options.profile_weeks = 0;
  EXPECT_EQ(field_of(ForecastPrices(history, times, options)), "profile_weeks");
  options = {};
  options.band_weights[2].weekly_shape = INFINITY;
  EXPECT_EQ(field_of(ForecastPrices(history, times, options)), "band_weights/2");
}

TEST(PriceForecaster, FitWithTooFewSamplesNamesTheBand) {
  PriceForecastTerms t;
  t.lead_s = 0;
  StatusOr<std::vector<PriceBlendWeights>> w = FitPriceBlendWeights({t}, {1.0});
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(w.status().field(), "band_weights/0");
  EXPECT_EQ(FitPriceBlendWeights({t}, {}).status().field(), "actual_dkk_per_kwh");
}

}  // namespace
}  // namespace heatmpc
