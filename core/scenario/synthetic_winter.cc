#include "core/scenario/synthetic_winter.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "core/common/time.h"
#include "core/common/units.h"

namespace heatmpc {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;

double ClearSkyGhiWM2(double cos_zenith) {
  if (cos_zenith <= 0.01) return 0.0;
  return 1098.0 * cos_zenith * std::exp(-0.057 / cos_zenith);  // Haurwitz (1945)
}

// Relative price of an hour of the day in Danish local time (CET in winter): night trough,
// morning and evening peaks, as in DK2 day-ahead prices.
double PriceProfile(int hour_local) {
  static constexpr double kProfile[24] = {0.82, 0.78, 0.76, 0.75, 0.77, 0.85, 1.00, 1.22,
                                          1.28, 1.18, 1.08, 1.03, 1.00, 0.99, 1.02, 1.08,
                                          1.20, 1.38, 1.40, 1.28, 1.12, 1.00, 0.93, 0.86};
  return kProfile[hour_local % 24];
}

}  // namespace

double SolarZenithCosine(int64_t time_s, double latitude_deg, double longitude_deg) {
  const int n = DayOfYear(time_s);
  const double declination = 23.45 * kDegree * std::sin(2.0 * std::numbers::pi * (284 + n) / 365.0);
  // Equation of time (Spencer), minutes; small in January but cheap to include.
  const double b = 2.0 * std::numbers::pi * (n - 81) / 364.0;
  const double eot_min = 9.87 * std::sin(2 * b) - 7.53 * std::cos(b) - 1.5 * std::sin(b);
  const double utc_hours =
      static_cast<double>(((time_s % kSecondsPerDay) + kSecondsPerDay) % kSecondsPerDay) / 3600.0;
  const double solar_hours = utc_hours + longitude_deg / 15.0 + eot_min / 60.0;
  const double hour_angle = (solar_hours - 12.0) * 15.0 * kDegree;
  const double phi = latitude_deg * kDegree;
  return std::sin(phi) * std::sin(declination) +
         std::cos(phi) * std::cos(declination) * std::cos(hour_angle);
}

Scenario GenerateSyntheticWinter(const SyntheticWinterOptions& o) {
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int days = o.days + o.extra_days + 2;
  const double rho = 0.75;

  // Daily processes, one value per day (index 0 is the day before the start).
  std::vector<double> daily_mean_c(days), cloudiness(days), price_level(days);
  double t_anomaly = normal(rng) * o.day_to_day_std_k;
  double cloud_latent = normal(rng);
  double price_latent = normal(rng);
  const double cloud_offset = std::log(o.mean_cloudiness / (1.0 - o.mean_cloudiness));
  for (int d = 0; d < days; ++d) {
    t_anomaly = rho * t_anomaly + std::sqrt(1 - rho * rho) * o.day_to_day_std_k * normal(rng);
    cloud_latent = 0.5 * cloud_latent + std::sqrt(1 - 0.25) * 1.6 * normal(rng);
    price_latent = 0.7 * price_latent + std::sqrt(1 - 0.49) * normal(rng);
    cloudiness[d] = 1.0 / (1.0 + std::exp(-(cloud_offset + cloud_latent)));
    // Clear days are colder in winter (radiative cooling): couple the mean to the clouds.
    daily_mean_c[d] = o.mean_temperature_c + t_anomaly - 2.0 * (0.7 - cloudiness[d]);
    price_level[d] = o.mean_price_dkk_per_kwh * std::exp(0.25 * price_latent - 0.03);
  }

  Scenario s;
  s.name = "synthetic";
  s.description =
      "synthetic Danish winter (generated, not measured): seed " + std::to_string(o.seed);
  s.start_time_s = o.start_time_s;
  s.end_time_s = o.start_time_s + static_cast<int64_t>(o.days) * kSecondsPerDay;
  const int hours = (o.days + o.extra_days) * 24;
  double hourly_noise_k = 0.0;
  double cloud_noise = 0.0;
  for (int h = 0; h <= hours; ++h) {
    const int64_t t = o.start_time_s + static_cast<int64_t>(h) * 3600;
    // Day index with noon anchors: hour h is (h - 12) / 24 days after the first noon.
    const double day_pos = (h - 12) / 24.0 + 1.0;
    const int d0 = std::clamp(static_cast<int>(std::floor(day_pos)), 0, days - 2);
    const double f = std::clamp(day_pos - d0, 0.0, 1.0);
    const double mean_c = daily_mean_c[d0] + f * (daily_mean_c[d0 + 1] - daily_mean_c[d0]);
    const int day = std::clamp(static_cast<int>(std::floor(h / 24.0)) + 1, 0, days - 1);
    const double c_day = cloudiness[day];
    const double amplitude_k = 0.8 + 2.5 * (1.0 - c_day);
    const double utc_hour = static_cast<double>(h % 24);
    hourly_noise_k = 0.8 * hourly_noise_k + 0.6 * 0.3 * normal(rng);
    const double temperature_c =
        mean_c + amplitude_k * std::cos(2.0 * std::numbers::pi * (utc_hour - 13.0) / 24.0) +
        hourly_noise_k;
    cloud_noise = 0.6 * cloud_noise + 0.8 * 0.15 * normal(rng);
    const double c = std::clamp(c_day + cloud_noise, 0.0, 1.0);
    const double ghi = ClearSkyGhiWM2(SolarZenithCosine(t, o.latitude_deg, o.longitude_deg)) *
                       (1.0 - 0.75 * std::pow(c, 3.4));
    s.weather.push_back({t, KelvinFromCelsius(temperature_c), std::max(0.0, ghi)});

    const int64_t local_s = t + 3600;  // CET, winter
    const int local_hour = static_cast<int>((local_s % kSecondsPerDay) / 3600);
    const int local_day =
        std::clamp(static_cast<int>((local_s - o.start_time_s) / kSecondsPerDay) + 1, 0, days - 1);
    const int weekday = static_cast<int>((local_s / kSecondsPerDay + 3) % 7);  // 0 = Monday
    const double weekend = weekday >= 5 ? 0.88 : 1.0;
    const double noise = std::exp(0.06 * normal(rng));
    s.prices.push_back({t, price_level[local_day] * PriceProfile(local_hour) * weekend * noise});
  }
  return s;
}

}  // namespace heatmpc
