#include "core/control/internal/forecast_profile.h"

#include <gtest/gtest.h>

#include "core/common/time.h"
#include "core/forecast/price_forecaster.h"

namespace heatmpc {
namespace {

TEST(ForecastProfile, InterpolatesInsideAndCountsExtension) {
  const std::vector<std::pair<int64_t, double>> s = {{0, 0.0}, {3600, 10.0}};
  Profile p = SampleSeries(s, {0, 1800, 3600}, false, -1.0);
  EXPECT_EQ(p.extended, 0);
  EXPECT_DOUBLE_EQ(p.values[1], 5.0);
  // Past the end with less than a day of data: persistence of the last value.
  Profile q = SampleSeries(s, {7200}, false, -1.0);
  EXPECT_EQ(q.extended, 1);
  EXPECT_DOUBLE_EQ(q.values[0], 10.0);
}

TEST(ForecastProfile, PricesHoldForTheirHourAndRepeatYesterdayBeyondTheData) {
  std::vector<std::pair<int64_t, double>> prices;
  for (int h = 0; h < 24; ++h) prices.emplace_back(h * 3600, 0.1 * h);
  Profile p = SampleSeries(prices, {1800, 23 * 3600 + 1800, 24 * 3600 + 5 * 3600}, true, 1.0);
  EXPECT_DOUBLE_EQ(p.values[0], 0.0);
  EXPECT_DOUBLE_EQ(p.values[1], 2.3);
  EXPECT_DOUBLE_EQ(p.values[2], 0.5);  // the same hour a day earlier
  EXPECT_EQ(p.extended, 1);
}

// "The same hour yesterday" is the same Danish local hour: on the day summer time starts
// (30 March 2025, a 23-hour day) noon CEST repeats noon CET of the day before, 23 h back,
// not 11:00 CET.
TEST(ForecastProfile, PricesRepeatTheSameLocalHourAcrossAClockChange) {
  const int64_t local_midnight_s = *ParseTime("2025-03-28T23:00:00Z");  // 29 March, CET
  std::vector<std::pair<int64_t, double>> prices;
  for (int h = 0; h < 24; ++h) prices.emplace_back(local_midnight_s + h * 3600, 1.0 * h);
  Forecasts f;
  for (const auto& [t, v] : prices) f.prices.push_back({t, v});
  const int64_t noon_cest_s = *ParseTime("2025-03-30T10:00:00Z");
  const Profile p = SamplePrices(f, {noon_cest_s}, 3600);
  ASSERT_EQ(p.values.size(), 1u);
  EXPECT_DOUBLE_EQ(p.values[0], 12.0);
  EXPECT_EQ(p.extended, 1);
  // Weather follows the sun: a whole day of UTC back.
  const Profile w = SampleSeries(prices, {noon_cest_s}, true, -1.0);
  EXPECT_DOUBLE_EQ(w.values[0], 11.0);
}

TEST(ForecastProfile, NoDataUsesTheFallbackAndSaysSo) {
  Profile p = SampleSeries({}, {0, 3600}, true, 1.0);
  EXPECT_EQ(p.extended, 2);
  EXPECT_DOUBLE_EQ(p.values[0], 1.0);
}

// Since October 2025 the Nordic day-ahead market clears in quarter-hours: an hourly plan
// step must see the hour's mean price, not its first quarter's, and the last quarter covers
// 15 minutes, not an hour.
TEST(ForecastProfile, QuarterHourPricesAverageOverEachHourlyStep) {
  Forecasts f;
  const double quarters[] = {0.1, 0.1, 0.1, 0.9, 0.2, 0.4, 0.6, 0.8};
  for (int q = 0; q < 8; ++q) f.prices.push_back({q * 900, quarters[q]});
  const Profile p = SamplePrices(f, {0, 3600, 7200}, 3600);
  EXPECT_NEAR(p.values[0], 0.3, 1e-12);
  EXPECT_NEAR(p.values[1], 0.5, 1e-12);
  EXPECT_EQ(p.extended, 1) << "only the third hour lies beyond the last quarter";
  // Hourly prices give the hour's price exactly, as before.
  Forecasts hourly;
  hourly.prices = {{0, 0.25}, {3600, 0.75}};
  const Profile h = SamplePrices(hourly, {0, 3600}, 3600);
  EXPECT_DOUBLE_EQ(h.values[0], 0.25);
  EXPECT_DOUBLE_EQ(h.values[1], 0.75);
  EXPECT_EQ(h.extended, 0);
}

// flex_mpc.prices_beyond_published "forecast": the hours past the published prices come
// from the price forecaster; the published hours are unchanged, and the same steps count
// as extended.
TEST(ForecastProfile, PricesPastThePublishedOnesComeFromTheForecasterWhenAsked) {
  Forecasts f;
  const int64_t start_s = 1704067200;  // 2024-01-01T00:00Z
  const int hours = 5 * 7 * 24;        // five weeks, a daily and a weekly pattern
  for (int h = 0; h < hours; ++h) {
    const double price = 0.5 + 0.3 * ((h % 24) >= 16 && (h % 24) < 20) + 0.1 * ((h / 24) % 7 == 5);
    f.prices.push_back({start_s + h * 3600, price});
  }
  const int64_t known_until_s = start_s + hours * 3600;
  std::vector<int64_t> times;
  for (int h = -3; h < 21; ++h) times.push_back(known_until_s + h * 3600);
  const Profile yesterday = SamplePrices(f, times, 3600);
  const Profile forecast = SamplePricesForecast(f, times, 3600);
  EXPECT_EQ(forecast.extended, 21);
  EXPECT_EQ(forecast.extended, yesterday.extended);
  std::vector<int64_t> beyond(times.begin() + 3, times.end());
  const StatusOr<std::vector<double>> expected = ForecastPrices(f.prices, beyond);
  ASSERT_TRUE(expected.ok()) << expected.status().message();
  bool differs = false;
  for (size_t j = 0; j < times.size(); ++j) {
    if (j < 3) {
      EXPECT_DOUBLE_EQ(forecast.values[j], yesterday.values[j]) << "published hour " << j;
    } else {
      EXPECT_NEAR(forecast.values[j], (*expected)[j - 3], 1e-12) << j;
      differs = differs || std::abs(forecast.values[j] - yesterday.values[j]) > 1e-6;
    }
  }
  EXPECT_TRUE(differs) << "the forecast repeated yesterday exactly";
  // Prices the forecaster refuses (out of order) keep the same hour a day earlier.
  Forecasts unordered = f;
  std::swap(unordered.prices[10], unordered.prices[11]);
  const Profile kept = SamplePricesForecast(unordered, times, 3600);
  EXPECT_EQ(kept.values, SamplePrices(unordered, times, 3600).values);
}

TEST(ForecastProfile, PvFromIrradianceWithoutPvForecast) {
  Profile p = SamplePv(Forecasts{}, {0}, {500.0}, 35.8, 0.18);
  EXPECT_NEAR(p.values[0], 0.18 * 35.8 * 500.0, 1e-9);
}

}  // namespace
}  // namespace heatmpc
