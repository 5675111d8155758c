#include "core/sim/plant.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/common/units.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

constexpr int64_t kStart = 1609459200;  // 2021-01-01T00:00:00Z

Setpoints AllOpen(bool on, double supply_c) {
  Setpoints sp;
  sp.heat_pump_on = on;
  sp.supply_temperature_k = KelvinFromCelsius(supply_c);
  sp.valves_open.assign(testing::DefaultHouse().rooms.size(), true);
  return sp;
}

Plant MakePlant(PlantOptions options = {}) {
  StatusOr<Plant> plant = Plant::Create(testing::DefaultHouse(), options, kStart, 3);
  EXPECT_TRUE(plant.ok()) << plant.status().message();
  return std::move(plant).value();
}

TEST(Plant, EnergyBalanceClosesOverADay) {
  Plant plant = MakePlant();
  const double stored_before_j = plant.StoredEnergyJ();
  double inflow_j = 0.0;
  const PlantEnvironment env{KelvinFromCelsius(-2.0), 150.0, std::nullopt};
  for (int k = 0; k < 1440; ++k) {
    Setpoints sp = AllOpen(true, 30.0);
    sp.valves_open[k / 60 % 11] = false;  // change the valve configuration every hour
    const PlantStepResult r = plant.Step(sp, env);
    inflow_j += (r.heat_w + r.solar_w + r.internal_gain_w - r.loss_w) * r.step_s;
  }
  const double change_j = plant.StoredEnergyJ() - stored_before_j;
  EXPECT_GT(std::abs(inflow_j), 1e6);  // the day did move energy
  EXPECT_NEAR(change_j, inflow_j, 1e-6 * std::abs(stored_before_j));
  EXPECT_GE(plant.cached_configurations(), 11u);
}

TEST(Plant, RefusesRestartInsideMinimumOffTime) {
  Plant plant = MakePlant();
  const PlantEnvironment env{KelvinFromCelsius(0.0), 0.0, std::nullopt};
  for (int k = 0; k < 60; ++k) plant.Step(AllOpen(true, 30.0), env);
  for (int k = 0; k < 60; ++k) EXPECT_FALSE(plant.Step(AllOpen(false, 30.0), env).compressor_on);
  // One hour after switching off: the on-command is refused.
  PlantStepResult r = plant.Step(AllOpen(true, 30.0), env);
  EXPECT_TRUE(r.restart_refused);
  EXPECT_FALSE(r.compressor_on);
  EXPECT_EQ(r.electric_w, 0.0);
  for (int k = 0; k < 119; ++k) EXPECT_TRUE(plant.Step(AllOpen(true, 30.0), env).restart_refused);
  // Three hours after switching off it starts.
  r = plant.Step(AllOpen(true, 30.0), env);
  EXPECT_FALSE(r.restart_refused);
  EXPECT_TRUE(r.compressor_on);
  EXPECT_TRUE(r.compressor_started);
}

TEST(Plant, SupplyTemperatureLagsItsReference) {
  PlantOptions options;
  options.supply_time_constant_s = 600.0;
  Plant plant = MakePlant(options);
  const PlantEnvironment env{KelvinFromCelsius(0.0), 0.0, std::nullopt};
  const double start_k = plant.supply_temperature_k();
  const double command_k = KelvinFromCelsius(28.0);
  ASSERT_GT(command_k - start_k, 2.0);
  const PlantStepResult first = plant.Step(AllOpen(true, 28.0), env);
  EXPECT_LT(first.supply_temperature_k, start_k + 0.2 * (command_k - start_k));
  for (int k = 1; k < 10; ++k) plant.Step(AllOpen(true, 28.0), env);
  // After one time constant about 63 % of the way (the slab warms a little meanwhile).
  const double fraction = (plant.supply_temperature_k() - start_k) / (command_k - start_k);
  EXPECT_NEAR(fraction, 0.63, 0.08);
  for (int k = 0; k < 50; ++k) plant.Step(AllOpen(true, 28.0), env);
  EXPECT_NEAR(plant.supply_temperature_k(), command_k, 0.05);
}

TEST(Plant, CannotModulateBelowMinimumElectricPower) {
  Plant plant = MakePlant();
  const PlantEnvironment env{KelvinFromCelsius(5.0), 0.0, std::nullopt};
  Setpoints sp = AllOpen(true, 25.0);
  sp.valves_open.assign(sp.valves_open.size(), false);
  sp.valves_open[2] = true;  // one small circuit: far less heat than P_h(250 W)
  int starts = 0, on_steps = 0;
  double max_supply_k = 0.0;
  for (int k = 0; k < 4 * 60; ++k) {
    const PlantStepResult r = plant.Step(sp, env);
    EXPECT_TRUE(r.heat_pump_enabled);
    if (r.compressor_on) {
      ++on_steps;
      EXPECT_GE(r.electric_w, testing::DefaultHouse().heat_pump.electric_power_min_w);
    } else {
      EXPECT_EQ(r.electric_w, 0.0);
    }
    starts += r.compressor_started ? 1 : 0;
    max_supply_k = std::max(max_supply_k, r.supply_temperature_k);
  }
  EXPECT_GT(max_supply_k, KelvinFromCelsius(25.0) + 1.5);  // overshoots the command
  EXPECT_GE(starts, 3);                                    // and cycles
  EXPECT_LT(on_steps, 4 * 60);
}

TEST(Plant, NoFlowMeansNoCompressor) {
  Plant plant = MakePlant();
  Setpoints sp = AllOpen(true, 30.0);
  sp.valves_open.assign(sp.valves_open.size(), false);
  const PlantStepResult r = plant.Step(sp, {KelvinFromCelsius(0.0), 0.0, std::nullopt});
  EXPECT_FALSE(r.compressor_on);
  EXPECT_EQ(r.heat_w, 0.0);
}

TEST(Plant, PerturbationIsSeededAndBounded) {
  PlantOptions a, b;
  a.seed = 7;
  b.seed = 8;
  const Plant p1 = MakePlant(a), p2 = MakePlant(a), p3 = MakePlant(b);
  const HouseConfig& nominal = testing::DefaultHouse();
  bool differs = false;
  for (size_t i = 0; i < nominal.rooms.size(); ++i) {
    const double c1 = p1.perturbed_house().rooms[i].floor_capacity_j_per_k;
    EXPECT_EQ(c1, p2.perturbed_house().rooms[i].floor_capacity_j_per_k);
    EXPECT_LE(std::abs(c1 / nominal.rooms[i].floor_capacity_j_per_k - 1.0), 0.1 + 1e-12);
    differs |= c1 != p3.perturbed_house().rooms[i].floor_capacity_j_per_k;
  }
  EXPECT_TRUE(differs);
}

TEST(Plant, LognormalPerturbationScattersEveryParameterWithTheGivenSigma) {
  // The harder campaign family: every parameter, walls included, times exp(0.15 z). Over
  // 8 seeds x (11 rooms x 7 parameters + 22 walls) the log-ratios have mean ~0 and standard
  // deviation ~0.15, and some exceed the uniform family's +-25 % (heavier tails).
  const HouseConfig& nominal = testing::DefaultHouse();
  std::vector<double> logs;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    PlantOptions o;
    o.seed = seed;
    o.parameter_perturbation = 0.15;
    o.perturbation_distribution = PerturbationDistribution::kLognormal;
    const Plant p = MakePlant(o);
    const HouseConfig& h = p.perturbed_house();
    for (size_t i = 0; i < nominal.rooms.size(); ++i) {
      const RoomConfig &r = h.rooms[i], &n = nominal.rooms[i];
      for (const auto& [a, b] : {std::pair{r.floor_capacity_j_per_k, n.floor_capacity_j_per_k},
                                 {r.air_capacity_j_per_k, n.air_capacity_j_per_k},
                                 {r.solar_gain_w, n.solar_gain_w},
                                 {r.floor_conductance_w_per_k, n.floor_conductance_w_per_k},
                                 {r.ambient_conductance_w_per_k, n.ambient_conductance_w_per_k},
                                 {r.nominal_flow_kg_per_s, n.nominal_flow_kg_per_s}}) {
        ASSERT_GT(a, 0.0);
        logs.push_back(std::log(a / b));
      }
    }
    for (size_t w = 0; w < nominal.inner_walls.size(); ++w) {
      logs.push_back(std::log(h.inner_walls[w].conductance_w_per_k /
                              nominal.inner_walls[w].conductance_w_per_k));
    }
  }
  double mean = 0.0, squares = 0.0, largest = 0.0;
  for (double l : logs) mean += l / static_cast<double>(logs.size());
  for (double l : logs) {
    squares += (l - mean) * (l - mean) / static_cast<double>(logs.size() - 1);
    largest = std::max(largest, std::abs(l));
  }
  EXPECT_NEAR(mean, 0.0, 0.03);
  EXPECT_NEAR(std::sqrt(squares), 0.15, 0.03);
  EXPECT_GT(largest, std::log(1.25));
}

TEST(Plant, SensorsAreNoisyButUnbiasedOnAverage) {
  PlantOptions options;
  options.room_sensor_bias_k = 0.0;
  Plant plant = MakePlant(options);
  const double truth_k = plant.room_temperatures_k()(0);
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double e = *plant.Measure(273.15, 0.0).room_temperature_k[0] - truth_k;
    sum += e;
    sum2 += e * e;
  }
  EXPECT_NEAR(sum / 2000, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sum2 / 2000), options.room_sensor_noise_k, 0.01);
}

TEST(PlantOptions, ValidateNamesEveryBrokenField) {
  PlantOptions o;
  EXPECT_TRUE(o.Validate().empty());
  o.slab_coupling_ratio = 0.5;
  o.step_s = 0.0;
  const FieldProblems problems = o.Validate();
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0].path, "step_s");
  EXPECT_EQ(problems[1].path, "slab_coupling_ratio");
  StatusOr<Plant> plant = Plant::Create(testing::DefaultHouse(), o, kStart, 1);
  ASSERT_FALSE(plant.ok());
  EXPECT_EQ(plant.status().field(), "step_s");
  EXPECT_NE(plant.status().message().find("slab_coupling_ratio: must be > 1"), std::string::npos);
}

}  // namespace
}  // namespace heatmpc
