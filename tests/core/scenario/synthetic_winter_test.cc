#include "core/scenario/synthetic_winter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/time.h"
#include "core/common/units.h"

namespace heatmpc {
namespace {

TEST(SyntheticWinter, IsDeterministicPerSeed) {
  SyntheticWinterOptions o;
  const Scenario a = GenerateSyntheticWinter(o), b = GenerateSyntheticWinter(o);
  o.seed = 2;
  const Scenario c = GenerateSyntheticWinter(o);
  ASSERT_EQ(a.weather.size(), b.weather.size());
  for (size_t i = 0; i < a.weather.size(); ++i) {
    EXPECT_EQ(a.weather[i].outdoor_temperature_k, b.weather[i].outdoor_temperature_k);
    EXPECT_EQ(a.prices[i].price_dkk_per_kwh, b.prices[i].price_dkk_per_kwh);
  }
  EXPECT_NE(a.weather[100].outdoor_temperature_k, c.weather[100].outdoor_temperature_k);
}

TEST(SyntheticWinter, LooksLikeADanishJanuary) {
  SyntheticWinterOptions o;
  o.days = 31;
  double t_sum = 0.0, g_sum = 0.0, night_price = 0.0, evening_price = 0.0;
  int nights = 0, evenings = 0;
  const Scenario s = GenerateSyntheticWinter(o);
  for (size_t i = 0; i < 31 * 24; ++i) {
    const WeatherPoint& w = s.weather[i];
    t_sum += CelsiusFromKelvin(w.outdoor_temperature_k);
    g_sum += w.solar_irradiance_w_m2;
    const int hour = UtcFromUnixSeconds(w.time_s).hour;
    if (hour <= 5 || hour >= 16) {
      EXPECT_EQ(w.solar_irradiance_w_m2, 0.0) << hour;
    }
    if (hour >= 1 && hour <= 4) night_price += s.prices[i].price_dkk_per_kwh, ++nights;
    if (hour >= 16 && hour <= 18) evening_price += s.prices[i].price_dkk_per_kwh, ++evenings;
  }
  EXPECT_NEAR(t_sum / (31 * 24), 1.0, 3.0);
  EXPECT_GT(g_sum / (31 * 24), 5.0);
  EXPECT_LT(g_sum / (31 * 24), 40.0);
  EXPECT_GT(evening_price / evenings, 1.4 * night_price / nights);
}

TEST(SyntheticWinter, SunIsHighestNearLocalSolarNoon) {
  const int64_t day = UnixSecondsFromUtc({2021, 1, 15, 0, 0, 0});
  double best = -1.0;
  int best_minute = 0;
  for (int m = 0; m < 24 * 60; m += 5) {
    const double c = SolarZenithCosine(day + m * 60, 55.7, 12.5);
    if (c > best) best = c, best_minute = m;
  }
  EXPECT_NEAR(best_minute / 60.0, 11.4, 0.3);  // 12:00 - 12.5/15 h + equation of time
  EXPECT_NEAR(best, std::sin((90 - 55.7 - 21.2) * 3.14159265 / 180), 0.02);
}

}  // namespace
}  // namespace heatmpc
