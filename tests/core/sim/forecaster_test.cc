#include "core/sim/forecaster.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/time.h"
#include "core/scenario/synthetic_winter.h"

namespace heatmpc {
namespace {

int64_t Utc(int day, int hour) { return UnixSecondsFromUtc({2021, 1, day, hour, 0, 0}); }

TEST(Forecaster, NextDaysPricesAppearAtNoonUtc) {
  // Before 12:00 UTC only the current Danish day (ending 23:00 UTC) is known.
  EXPECT_EQ(Forecaster::PricesKnownUntilS(Utc(5, 11), 12), Utc(5, 23));
  EXPECT_EQ(Forecaster::PricesKnownUntilS(Utc(5, 12), 12), Utc(6, 23));
  // 23:30 UTC is already the next Danish day, whose successor was published at noon.
  EXPECT_EQ(Forecaster::PricesKnownUntilS(Utc(5, 23) + 1800, 12), Utc(6, 23));
}

TEST(Forecaster, ForecastsRespectPublicationAndErrorsGrowWithLead) {
  SyntheticWinterOptions o;
  o.days = 20;
  const Scenario s = GenerateSyntheticWinter(o);
  Forecaster forecaster(s, SolarConfig{}, ForecastOptions{});
  double e1 = 0.0, e24 = 0.0;
  int count = 0;
  for (int64_t t = s.start_time_s; t < s.start_time_s + 18 * 86400; t += 3600) {
    const Forecasts& f = forecaster.At(t + 900);
    EXPECT_EQ(f.issued_at_s, t);
    ASSERT_EQ(f.weather.size(), 49u);
    ASSERT_FALSE(f.prices.empty());
    EXPECT_LT(f.prices.back().time_s, Forecaster::PricesKnownUntilS(t + 900, 12));
    EXPECT_EQ(f.weather[0].outdoor_temperature_k, WeatherAt(s.weather, t).outdoor_temperature_k);
    const double d1 =
        f.weather[1].outdoor_temperature_k - WeatherAt(s.weather, t + 3600).outdoor_temperature_k;
    const double d24 =
        f.weather[24].outdoor_temperature_k - WeatherAt(s.weather, t + 86400).outdoor_temperature_k;
    e1 += d1 * d1;
    e24 += d24 * d24;
    ++count;
  }
  e1 = std::sqrt(e1 / count);
  e24 = std::sqrt(e24 / count);
  EXPECT_LT(e1, 0.6);
  EXPECT_GT(e24, 3.0 * e1);
  EXPECT_NEAR(e24, 1.5, 0.5);
}

TEST(Forecaster, PerfectForecastsAreTheTruth) {
  SyntheticWinterOptions o;
  o.days = 3;
  const Scenario s = GenerateSyntheticWinter(o);
  ForecastOptions fo;
  fo.perfect = true;
  Forecaster forecaster(s, SolarConfig{}, fo);
  const Forecasts& f = forecaster.At(s.start_time_s + 5 * 3600);
  // An empty forecast would pass the loop below: it must cover the 48 h ahead.
  ASSERT_EQ(f.weather.size(), 49u);
  ASSERT_FALSE(f.prices.empty());
  for (const PricePoint& p : f.prices) {
    EXPECT_EQ(p.price_dkk_per_kwh, PriceAt(s.prices, p.time_s));
  }
  for (const WeatherPoint& p : f.weather) {
    EXPECT_EQ(p.outdoor_temperature_k, WeatherAt(s.weather, p.time_s).outdoor_temperature_k);
  }
}

}  // namespace
}  // namespace heatmpc
