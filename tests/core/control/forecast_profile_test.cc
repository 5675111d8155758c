#include "core/control/internal/forecast_profile.h"

#include <gtest/gtest.h>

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

TEST(ForecastProfile, PvFromIrradianceWithoutPvForecast) {
  Profile p = SamplePv(Forecasts{}, {0}, {500.0}, 35.8, 0.18);
  EXPECT_NEAR(p.values[0], 0.18 * 35.8 * 500.0, 1e-9);
}

}  // namespace
}  // namespace heatmpc
