#include "core/kpis/kpis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace heatmpc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(Kpis, DiscomfortIntegratesDistanceOutsideTheBand) {
  KpiAccumulator acc({0.5, 0.5}, KpiOptions{.band_k = 1.0});
  const std::vector<double> refs = {294.15, 294.15};  // 21 C
  const std::vector<double> cold = {292.65, 294.15};  // 19.5 C, 21 C
  const std::vector<double> warm = {294.15, 296.65};  // 21 C, 23.5 C
  for (int k = 0; k < 2; ++k) acc.AddInterval({3600.0, &cold, &refs, 400.0, 150.0, 1000.0, 2.0});
  acc.AddInterval({1800.0, &warm, &refs, 0.0, 0.0, 0.0, 2.0});
  const Kpis k = acc.Finish();
  ASSERT_EQ(k.discomfort_kh_per_room.size(), 2u);
  EXPECT_NEAR(k.discomfort_kh_per_room[0], 0.5 * 2.0, 1e-12);  // 0.5 K for 2 h
  EXPECT_NEAR(k.discomfort_kh_per_room[1], 1.5 * 0.5, 1e-12);  // 1.5 K for 0.5 h
  EXPECT_NEAR(k.discomfort_cold_kh_per_room[0], 1.0, 1e-12);
  EXPECT_NEAR(k.discomfort_warm_kh_per_room[1], 0.75, 1e-12);
  EXPECT_NEAR(k.discomfort_kh_worst_room, 1.0, 1e-12);
  EXPECT_EQ(k.worst_room, 0);
  EXPECT_NEAR(k.discomfort_kh_mean_room, 0.875, 1e-12);
  EXPECT_NEAR(k.discomfort_kh, 1.75, 1e-12);
  EXPECT_NEAR(k.discomfort_cold_kh, 1.0, 1e-12);
  EXPECT_NEAR(k.discomfort_warm_kh, 0.75, 1e-12);
  // Mean error -0.75 K for 2 h, +1.25 K for 0.5 h.
  EXPECT_NEAR(k.comfort_rms_mean_k, std::sqrt((0.5625 * 2 + 1.5625 * 0.5) / 2.5), 1e-12);
  // Rooms: (1.5^2 + 0) for 2 h and (0 + 2.5^2) for 0.5 h over 5 room-hours.
  EXPECT_NEAR(k.comfort_rms_k, std::sqrt((2.25 * 2 + 6.25 * 0.5) / 5.0), 1e-12);
  EXPECT_NEAR(k.heat_kwh, 2.0, 1e-12);
  EXPECT_NEAR(k.energy_kwh, 0.8, 1e-12);
  EXPECT_NEAR(k.grid_energy_kwh, 0.5, 1e-12);
  EXPECT_NEAR(k.pv_kwh, 0.3, 1e-12);
  EXPECT_NEAR(k.cost_dkk, 1.0, 1e-12);
  EXPECT_NEAR(k.hours, 2.5, 1e-12);
}

TEST(Kpis, TheThermostatEstimateCountsTheHoursWithWeatherReferencesAndPowerAtTheSamePrices) {
  KpiOptions options;
  std::vector<int64_t> asked_at;
  options.thermostat_electric_w = [&](int64_t t, double reference_k, double ambient_k,
                                      double solar) {
    asked_at.push_back(t);
    EXPECT_NEAR(reference_k, 294.15, 1e-12) << "the area-weighted mean reference";
    EXPECT_EQ(solar, 0.0) << "unknown sun counts as none";
    return 10.0 * (reference_k - ambient_k);  // 1000 W at 100 K below
  };
  KpiAccumulator acc({0.25, 0.75}, options);
  const std::vector<double> rooms = {294.15, 294.15}, refs = {294.15, 294.15};
  KpiInterval known{3600.0, &rooms, &refs, 500.0, 200.0, kNaN, 2.0};
  known.start_time_s = 1000;
  known.ambient_temperature_k = 194.15;
  acc.AddInterval(known);  // estimate 1000 W, grid 800 W: 1.6 DKK; measured 300 W: 0.6 DKK
  KpiInterval no_weather = known;
  no_weather.start_time_s = 4600;
  no_weather.ambient_temperature_k = kNaN;
  acc.AddInterval(no_weather);
  KpiInterval no_power = known;
  no_power.start_time_s = 8200;
  no_power.electric_power_w = kNaN;
  acc.AddInterval(no_power);
  const std::vector<double> one_reference_unknown = {294.15, kNaN};
  KpiInterval no_reference = known;
  no_reference.start_time_s = 11800;
  no_reference.reference_k = &one_reference_unknown;
  acc.AddInterval(no_reference);
  const Kpis k = acc.Finish();
  EXPECT_EQ(asked_at, std::vector<int64_t>({1000}));
  EXPECT_NEAR(k.thermostat_estimate_known_hours, 1.0, 1e-12);
  EXPECT_NEAR(k.thermostat_estimate_energy_kwh, 1.0, 1e-12);
  EXPECT_NEAR(k.thermostat_estimate_grid_energy_kwh, 0.8, 1e-12);
  EXPECT_NEAR(k.thermostat_estimate_cost_dkk, 1.6, 1e-12);
  EXPECT_NEAR(k.cost_while_estimated_dkk, 0.6, 1e-12) << "the measured cost of the same hour";
  EXPECT_NEAR(k.cost_dkk, 1.8, 1e-12) << "three hours with power known";
}

TEST(Kpis, AnAsymmetricBandCountsColdAndWarmFromTheirOwnSidesAndEachRoomsMeanError) {
  // Cold below reference - 0.5 K, warm above reference + 1.5 K.
  KpiAccumulator acc({0.5, 0.5}, KpiOptions{.band_cold_k = 0.5, .band_warm_k = 1.5});
  const std::vector<double> refs = {294.15, 294.15};
  const std::vector<double> first = {293.45, 295.45};   // -0.7 K (0.2 K cold), +1.3 K (ok)
  const std::vector<double> second = {294.05, 295.95};  // -0.1 K (ok), +1.8 K (0.3 K warm)
  acc.AddInterval({3600.0, &first, &refs});
  acc.AddInterval({3600.0, &second, &refs});
  const Kpis k = acc.Finish();
  EXPECT_NEAR(k.discomfort_cold_kh_per_room[0], 0.2, 1e-9);
  EXPECT_NEAR(k.discomfort_warm_kh_per_room[0], 0.0, 1e-12);
  EXPECT_NEAR(k.discomfort_cold_kh_per_room[1], 0.0, 1e-12);
  EXPECT_NEAR(k.discomfort_warm_kh_per_room[1], 0.3, 1e-9);
  EXPECT_EQ(k.band_cold_k, 0.5);
  EXPECT_EQ(k.band_warm_k, 1.5);
  // Room 0 sits 0.4 K below its reference on average though only 0.2 K h is cold.
  ASSERT_EQ(k.mean_error_k_per_room.size(), 2u);
  EXPECT_NEAR(k.mean_error_k_per_room[0], -0.4, 1e-9);
  EXPECT_NEAR(k.mean_error_k_per_room[1], 1.55, 1e-9);
  // A symmetric band_k alone still gives both sides.
  KpiAccumulator symmetric({1.0}, KpiOptions{.band_k = 0.6});
  const std::vector<double> one_ref = {294.15}, cold = {293.45};
  symmetric.AddInterval({3600.0, &cold, &one_ref});
  EXPECT_NEAR(symmetric.Finish().discomfort_cold_kh, 0.1, 1e-9);
}

TEST(Kpis, InsideTheBandIsNoDiscomfort) {
  KpiAccumulator acc({1.0}, KpiOptions{.band_k = 1.0});
  const std::vector<double> refs = {293.15}, t = {294.10};
  acc.AddInterval({600.0, &t, &refs});
  EXPECT_EQ(acc.Finish().discomfort_kh, 0.0);
}

TEST(Kpis, UnknownValuesAreLeftOutNotCountedAsZero) {
  KpiAccumulator acc({0.5, 0.5}, KpiOptions{.band_k = 0.5});
  const std::vector<double> refs = {294.15, 294.15};
  const std::vector<double> half = {292.15, kNaN};  // room 1 unknown: 2 K cold in room 0
  acc.AddInterval({3600.0, &half, &refs, kNaN, kNaN, kNaN, 1.0});
  const Kpis k = acc.Finish();
  EXPECT_NEAR(k.discomfort_kh_per_room[0], 1.5, 1e-12);
  EXPECT_EQ(k.discomfort_kh_per_room[1], 0.0);
  EXPECT_NEAR(k.room_known_hours, 1.0, 1e-12);
  EXPECT_EQ(k.comfort_rms_mean_k, 0.0) << "the mean needs every room";
  EXPECT_EQ(k.energy_kwh, 0.0);
  EXPECT_EQ(k.energy_known_hours, 0.0);
}

TEST(Kpis, CountsStartsFallbacksAndStepTimes) {
  KpiAccumulator acc({1.0}, {});
  acc.AddCompressorStart();
  acc.AddCompressorStart();
  acc.AddRefusedRestart();
  acc.AddLowLoadStop();
  for (int ms = 1; ms <= 100; ++ms)
    acc.AddControlStep(ms % 10 == 0, static_cast<double>(ms), ms == 1);
  const Kpis k = acc.Finish();
  EXPECT_EQ(k.compressor_starts, 2);
  EXPECT_EQ(k.refused_restarts, 1);
  EXPECT_EQ(k.low_load_stops, 1);
  EXPECT_EQ(k.fallback_steps, 10);
  EXPECT_EQ(k.commanded_starts, 1);
  EXPECT_EQ(k.control_steps, 100);
  EXPECT_EQ(k.step_ms_median, 50.0);
  EXPECT_EQ(k.step_ms_p99, 99.0);
  EXPECT_EQ(k.step_ms_max, 100.0);
}

// The service's feeder (stored samples, each held until the next) and the simulator's
// (exact intervals) give the same numbers for the same history.
TEST(Kpis, HistoryFeederAgreesWithIntervals) {
  const int64_t t0 = 1609459200;
  KpiHistory h;
  h.hold_max_s = 1800.0;
  h.room_temperature_k.resize(2);
  h.reference_k.resize(2);
  KpiAccumulator direct({0.4, 0.6}, {.band_k = 0.5});
  auto add = [](HeldSeries* s, int64_t t, double v) {
    s->time_s.push_back(t);
    s->value.push_back(v);
  };
  for (int k = 0; k < 8; ++k) {
    const int64_t t = t0 + k * 900;
    const double a = 293.15 + 0.3 * k, b = 294.65 - 0.4 * k, e = k % 3 == 0 ? 0.0 : 800.0;
    const double ref = k < 4 ? 294.15 : 293.15;
    add(&h.room_temperature_k[0], t, a);
    add(&h.room_temperature_k[1], t, b);
    add(&h.reference_k[0], t, ref);  // each control step writes the reference in force
    add(&h.reference_k[1], t, ref);
    add(&h.electric_power_w, t, e);
    const std::vector<double> temps = {a, b}, refs = {ref, ref};
    direct.AddInterval({900.0, &temps, &refs, e, kNaN, kNaN, 0.5});
    if (k > 0 && e > 0.0 && (k - 1) % 3 == 0) direct.AddCompressorStart();
  }
  add(&h.price_dkk_per_kwh, t0 - 600, 0.5);
  add(&h.price_dkk_per_kwh, t0 + 3600, 0.5);
  KpiAccumulator fed({0.4, 0.6}, {.band_k = 0.5});
  AccumulateHistory(h, t0, t0 + 8 * 900, &fed);
  const Kpis a = direct.Finish(), b = fed.Finish();
  EXPECT_NEAR(a.energy_kwh, b.energy_kwh, 1e-12);
  EXPECT_NEAR(a.cost_dkk, b.cost_dkk, 1e-12);
  EXPECT_EQ(a.compressor_starts, b.compressor_starts);
  EXPECT_GT(a.compressor_starts, 0);
  EXPECT_NEAR(a.discomfort_kh, b.discomfort_kh, 1e-12);
  EXPECT_GT(a.discomfort_kh, 0.0);
  EXPECT_NEAR(a.comfort_rms_mean_k, b.comfort_rms_mean_k, 1e-12);
  EXPECT_NEAR(a.comfort_rms_k, b.comfort_rms_k, 1e-12);
  EXPECT_NEAR(b.hours, 2.0, 1e-12);
}

TEST(Kpis, ASampleHoldsAtMostItsLimit) {
  KpiHistory h;
  h.hold_max_s = 1800.0;
  h.room_temperature_k.resize(1);
  h.reference_k.resize(1);
  const int64_t t0 = 1609459200;
  h.electric_power_w.time_s = {t0};
  h.electric_power_w.value = {1000.0};
  KpiAccumulator acc({1.0}, {});
  AccumulateHistory(h, t0, t0 + 7200, &acc);
  const Kpis k = acc.Finish();
  EXPECT_NEAR(k.energy_kwh, 0.5, 1e-12) << "1 kW for the 30 minutes it holds, not 2 h";
  EXPECT_NEAR(k.energy_known_hours, 0.5, 1e-12);
  EXPECT_NEAR(k.hours, 2.0, 1e-12);
}

}  // namespace
}  // namespace heatmpc
