#include "core/sim/kpis.h"

#include <gtest/gtest.h>

#include <cmath>

namespace heatmpc {
namespace {

TEST(Kpis, DiscomfortIntegratesDistanceOutsideTheBand) {
  KpiAccumulator acc({0.5, 0.5}, KpiOptions{.band_k = 1.0});
  const std::vector<double> refs = {294.15, 294.15};  // 21 C
  const std::vector<double> cold = {292.65, 294.15};  // 19.5 C, 21 C
  const std::vector<double> warm = {294.15, 296.65};  // 21 C, 23.5 C
  for (int k = 0; k < 2; ++k)
    acc.AddPlantSample({3600.0, &cold, &refs, 1000.0, 400.0, 250.0, 150.0, 2.0});
  acc.AddPlantSample({1800.0, &warm, &refs, 0.0, 0.0, 0.0, 0.0, 2.0});
  const Kpis k = acc.Finish();
  ASSERT_EQ(k.discomfort_kh_per_zone.size(), 2u);
  EXPECT_NEAR(k.discomfort_kh_per_zone[0], 0.5 * 2.0, 1e-12);  // 0.5 K for 2 h
  EXPECT_NEAR(k.discomfort_kh_per_zone[1], 1.5 * 0.5, 1e-12);  // 1.5 K for 0.5 h
  EXPECT_NEAR(k.discomfort_kh_worst_zone, 1.0, 1e-12);
  EXPECT_NEAR(k.discomfort_kh_mean_zone, 0.875, 1e-12);
  EXPECT_NEAR(k.discomfort_cold_kh_total, 1.0, 1e-12);
  EXPECT_NEAR(k.discomfort_warm_kh_total, 0.75, 1e-12);
  // Mean error -0.75 K for 2 h, +1.25 K for 0.5 h.
  EXPECT_NEAR(k.comfort_rms_mean_k, std::sqrt((0.5625 * 2 + 1.5625 * 0.5) / 2.5), 1e-12);
  EXPECT_NEAR(k.heat_kwh, 2.0, 1e-12);
  EXPECT_NEAR(k.electric_kwh, 0.8, 1e-12);
  EXPECT_NEAR(k.grid_kwh, 0.5, 1e-12);
  EXPECT_NEAR(k.pv_kwh, 0.3, 1e-12);
  EXPECT_NEAR(k.cost_dkk, 1.0, 1e-12);
  EXPECT_NEAR(k.simulated_hours, 2.5, 1e-12);
}

TEST(Kpis, InsideTheBandIsNoDiscomfort) {
  KpiAccumulator acc({1.0}, KpiOptions{.band_k = 1.0});
  const std::vector<double> refs = {293.15}, t = {294.10};
  acc.AddPlantSample({600.0, &t, &refs});
  EXPECT_EQ(acc.Finish().discomfort_kh_total, 0.0);
}

TEST(Kpis, CountsStartsFallbacksAndStepTimes) {
  KpiAccumulator acc({1.0}, {});
  const std::vector<double> refs = {293.15}, t = {293.15};
  KpiAccumulator::PlantSample s{60.0, &t, &refs};
  s.compressor_started = true;
  acc.AddPlantSample(s);
  s.restart_refused = true;
  acc.AddPlantSample(s);
  Setpoints sp;
  for (int ms = 1; ms <= 100; ++ms) {
    sp.source = ms % 10 == 0 ? SetpointSource::kFallback : SetpointSource::kComfortMpc;
    acc.AddControlStep(sp, static_cast<double>(ms), ms == 1);
  }
  const Kpis k = acc.Finish();
  EXPECT_EQ(k.hp_starts, 2);
  EXPECT_EQ(k.refused_restarts, 1);
  EXPECT_EQ(k.fallback_steps, 10);
  EXPECT_EQ(k.controller_starts, 1);
  EXPECT_EQ(k.control_steps, 100);
  EXPECT_EQ(k.step_ms_median, 50.0);
  EXPECT_EQ(k.step_ms_p99, 99.0);
  EXPECT_EQ(k.step_ms_max, 100.0);
}

}  // namespace
}  // namespace heatmpc
