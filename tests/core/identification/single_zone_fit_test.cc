// The single-zone fit of Identify (thesis section 4.2; SingleZoneIdentification).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/common/units.h"
#include "core/identification/identification.h"
#include "core/model/multizone_model.h"
#include "core/model/single_zone_model.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

// Three rooms of the thesis house (the multi-zone fit Identify also runs stays small); the
// single-zone section is the thesis's Table 4.1.
HouseConfig ThreeRoomHouse() { return testing::DefaultHouseFirstRooms(3); }

// The house as `truth`'s single-zone model sees it: every room at the lumped air
// temperature plus sensor noise, the heat P_h measured, heating in random two-hour blocks.
IdentificationData SimulateSingleZone(const HouseConfig& house, const SingleZoneConfig& truth,
                                      int days, double noise_k, uint64_t seed) {
  const SingleZoneModel model = SingleZoneModel::Create(truth, 900.0).value();
  const int n = static_cast<int>(house.rooms.size());
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_int_distribution<int> level(0, 2);
  IdentificationData data;
  for (const RoomConfig& r : house.rooms) data.room_ids.push_back(r.id);
  data.source = "test";
  Eigen::Vector2d x(KelvinFromCelsius(22.0), KelvinFromCelsius(21.0));
  double heat_w = 0.0;
  for (int k = 0; k < days * 96; ++k) {
    const double hour = (k % 96) / 4.0;
    IdentificationSample s;
    s.time_s = 1609459200 + 900 * k;
    for (int i = 0; i < n; ++i) s.room_temperature_k.push_back(x(1) + noise_k * noise(rng));
    s.outdoor_temperature_k = KelvinFromCelsius(2.0 + 4.0 * std::sin(2 * M_PI * (hour - 9) / 24));
    s.solar_irradiance_w_m2 = std::max(0.0, 500.0 * std::sin(M_PI * (hour - 8) / 8));
    if (k % 8 == 0) heat_w = 2000.0 * level(rng);  // 0, 2 or 4 kW
    s.heat_pump_on = heat_w > 0.0;
    s.valves_open.assign(n, s.heat_pump_on);
    s.supply_temperature_k = KelvinFromCelsius(s.heat_pump_on ? 30.0 : 22.0);
    s.heat_w = heat_w;
    x = model.Step(x, heat_w, {s.solar_irradiance_w_m2 / 1000.0, s.outdoor_temperature_k});
    data.samples.push_back(s);
  }
  return data;
}

IdentificationOptions ShortOptions() {
  IdentificationOptions o;
  o.holdout_s = 2 * 86400.0;
  o.min_fit_s = 2 * 86400.0;
  o.fit_single_zone = true;
  return o;
}

SingleZoneConfig Perturbed(SingleZoneConfig c) {
  c.floor_capacity_j_per_k *= 1.3;
  c.air_capacity_j_per_k *= 0.75;
  c.solar_gain_w *= 1.25;
  c.floor_conductance_w_per_k *= 0.7;
  c.ambient_conductance_w_per_k *= 1.35;
  return c;
}

double LogError(double value, double truth) { return std::abs(std::log(value / truth)); }

TEST(SingleZoneFit, MovesTowardsTheTruthAndPredictsBetter) {
  const HouseConfig prior = ThreeRoomHouse();
  const SingleZoneConfig truth = Perturbed(prior.single_zone);
  StatusOr<IdentificationResult> r =
      Identify(prior, SimulateSingleZone(prior, truth, 7, 0.02, 5), ShortOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  const SingleZoneIdentification& sz = r->single_zone;
  ASSERT_TRUE(sz.fitted) << sz.reason;
  EXPECT_TRUE(sz.accepted) << sz.reason;
  EXPECT_EQ(sz.reason.rfind("accepted: ", 0), 0u) << sz.reason;
  ASSERT_EQ(sz.old_rms_k.size(), 3u);
  ASSERT_EQ(sz.new_rms_k.size(), 3u);
  EXPECT_LT(sz.new_rms_k[2], 0.5 * sz.old_rms_k[2]);
  EXPECT_GT(sz.predictions, 0);
  EXPECT_LT(sz.fit.fit_rms_new_k, 0.5 * sz.fit.fit_rms_old_k);
  EXPECT_EQ(sz.measured_heat_samples, static_cast<int>(7 * 96));
  // The slow dynamics (loss to outdoors, the slab and its coupling, the sun) are determined.
  const SingleZoneConfig& fitted = r->house.single_zone;
  EXPECT_LT(LogError(fitted.ambient_conductance_w_per_k, truth.ambient_conductance_w_per_k),
            0.5 * LogError(prior.single_zone.ambient_conductance_w_per_k,
                           truth.ambient_conductance_w_per_k));
  EXPECT_LT(LogError(fitted.floor_capacity_j_per_k, truth.floor_capacity_j_per_k),
            LogError(prior.single_zone.floor_capacity_j_per_k, truth.floor_capacity_j_per_k));
  EXPECT_LT(LogError(fitted.floor_conductance_w_per_k, truth.floor_conductance_w_per_k),
            LogError(prior.single_zone.floor_conductance_w_per_k, truth.floor_conductance_w_per_k));
  EXPECT_LT(LogError(fitted.solar_gain_w, truth.solar_gain_w),
            LogError(prior.single_zone.solar_gain_w, truth.solar_gain_w));
  // Five parameters named by their house-file pointers, each with a standard error, and the
  // result house carries exactly those values.
  ASSERT_EQ(sz.parameters.size(), 5u);
  EXPECT_EQ(sz.parameters[0].path, "/single_zone/floor_capacity_j_per_k");
  EXPECT_EQ(sz.parameters[4].path, "/single_zone/ambient_conductance_w_per_k");
  EXPECT_EQ(sz.parameters[4].new_value, fitted.ambient_conductance_w_per_k);
  EXPECT_EQ(sz.parameters[4].old_value, prior.single_zone.ambient_conductance_w_per_k);
  for (const IdentifiedParameter& p : sz.parameters) {
    EXPECT_TRUE(std::isfinite(p.std_error) && p.std_error > 0.0) << p.path;
  }
  EXPECT_TRUE(ValidateHouse(r->house).empty());
}

TEST(SingleZoneFit, StaysAtThePriorWhenThereIsNothingToLearn) {
  const HouseConfig prior = ThreeRoomHouse();
  StatusOr<IdentificationResult> r =
      Identify(prior, SimulateSingleZone(prior, prior.single_zone, 7, 0.02, 8), ShortOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  const SingleZoneIdentification& sz = r->single_zone;
  ASSERT_TRUE(sz.fitted) << sz.reason;
  EXPECT_FALSE(sz.accepted) << sz.reason;
  EXPECT_EQ(sz.reason.rfind("rejected: too little improvement", 0), 0u) << sz.reason;
  for (const IdentifiedParameter& p : sz.parameters) {
    EXPECT_LT(LogError(p.new_value, p.old_value), 0.05) << p.path;
  }
  // Rejected: the result house keeps the prior's section.
  EXPECT_EQ(r->house.single_zone.floor_capacity_j_per_k, prior.single_zone.floor_capacity_j_per_k);
  EXPECT_EQ(r->house.single_zone.ambient_conductance_w_per_k,
            prior.single_zone.ambient_conductance_w_per_k);
}

TEST(SingleZoneFit, LearnsFromTheModelsHeatWhereNoneIsMeasured) {
  // A service's stored samples carry no heat: P_h is then the heat into the floors (eq.
  // 3.17) at the prior's EKF estimates. Data from the three rooms' own multi-zone model,
  // the prior single-zone section the whole eleven-room house's (Table 4.1): far off, and
  // learnable from the model's heat.
  const HouseConfig prior = ThreeRoomHouse();
  const MultiZoneModel model = MultiZoneModel::Create(prior, 900.0).value();
  const int n = model.room_count();
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::uniform_int_distribution<int> coin(0, 3);
  IdentificationData data;
  for (const RoomConfig& r : prior.rooms) data.room_ids.push_back(r.id);
  Eigen::VectorXd x = Eigen::VectorXd::Constant(2 * n, KelvinFromCelsius(21.0));
  std::vector<bool> valves(n, false);
  for (int k = 0; k < 7 * 96; ++k) {
    const double hour = (k % 96) / 4.0;
    IdentificationSample s;
    s.time_s = 1609459200 + 900 * k;
    for (int i = 0; i < n; ++i) s.room_temperature_k.push_back(x(n + i) + noise(rng));
    s.outdoor_temperature_k = KelvinFromCelsius(2.0 + 4.0 * std::sin(2 * M_PI * (hour - 9) / 24));
    s.solar_irradiance_w_m2 = std::max(0.0, 500.0 * std::sin(M_PI * (hour - 8) / 8));
    if (k % 8 == 0) {
      for (int i = 0; i < n; ++i) valves[i] = coin(rng) != 0;
    }
    s.valves_open = valves;
    s.heat_pump_on = (k / 16) % 3 != 2;
    s.supply_temperature_k = KelvinFromCelsius(s.heat_pump_on ? 30.0 : 22.0);
    MultiZoneInput u{model.FlowsForValves(valves), s.supply_temperature_k};
    if (!s.heat_pump_on) u.flow_kg_per_s.setZero();
    x = model.Step(x, u, {s.solar_irradiance_w_m2 / 1000.0, s.outdoor_temperature_k});
    data.samples.push_back(s);
  }
  StatusOr<IdentificationResult> r = Identify(prior, data, ShortOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  const SingleZoneIdentification& sz = r->single_zone;
  ASSERT_TRUE(sz.fitted) << sz.reason;
  EXPECT_EQ(sz.measured_heat_samples, 0);
  EXPECT_TRUE(sz.accepted) << sz.reason;
  EXPECT_LT(sz.new_rms_k[2], 0.5 * sz.old_rms_k[2]) << sz.reason;
}

TEST(SingleZoneFit, TooFewMeanTemperaturesIsNotFittedWithTheReason) {
  // The largest room (71 % of the floor) reports only every third sample: most samples have
  // no mean of the whole house. The multi-zone fit goes ahead.
  const HouseConfig prior = ThreeRoomHouse();
  IdentificationData data = SimulateSingleZone(prior, Perturbed(prior.single_zone), 7, 0.02, 5);
  for (size_t k = 0; k < data.samples.size(); ++k) {
    if (k % 3 != 0) data.samples[k].room_temperature_k[0].reset();
  }
  StatusOr<IdentificationResult> r = Identify(prior, data, ShortOptions());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_FALSE(r->single_zone.fitted);
  EXPECT_FALSE(r->single_zone.accepted);
  EXPECT_NE(r->single_zone.reason.find("90 % of the floor area"), std::string::npos)
      << r->single_zone.reason;
  EXPECT_TRUE(r->single_zone.parameters.empty());
  EXPECT_EQ(r->house.single_zone.floor_capacity_j_per_k, prior.single_zone.floor_capacity_j_per_k);
  EXPECT_FALSE(r->rooms.empty());  // the multi-zone validation ran
}

TEST(SingleZoneFit, OffByDefaultLeavesTheSectionAndSaysSo) {
  const HouseConfig prior = ThreeRoomHouse();
  IdentificationOptions o = ShortOptions();
  o.fit_single_zone = IdentificationOptions{}.fit_single_zone;
  ASSERT_FALSE(o.fit_single_zone);
  StatusOr<IdentificationResult> r =
      Identify(prior, SimulateSingleZone(prior, Perturbed(prior.single_zone), 7, 0.02, 5), o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_FALSE(r->single_zone.fitted);
  EXPECT_EQ(r->single_zone.reason, "not fitted: fit_single_zone is off");
  EXPECT_EQ(r->house.single_zone.ambient_conductance_w_per_k,
            prior.single_zone.ambient_conductance_w_per_k);
}

TEST(SingleZoneFit, RejectsABadAreaFractionNamingIt) {
  IdentificationOptions o = ShortOptions();
  o.single_zone_min_area_fraction = 0.0;
  ASSERT_EQ(o.Validate().size(), 1u);
  EXPECT_EQ(o.Validate()[0].path, "single_zone_min_area_fraction");
  o.single_zone_min_area_fraction = 1.5;
  ASSERT_EQ(o.Validate().size(), 1u);
  EXPECT_EQ(o.Validate()[0].path, "single_zone_min_area_fraction");
  o.single_zone_min_area_fraction = 1.0;
  EXPECT_TRUE(o.Validate().empty());
}

}  // namespace
}  // namespace heatmpc
