// The thermostat estimate behind the money figures of past days (core/control/
// thermostat_estimate.h): the steady state of the single-zone model at the commissioned
// heating curve's COP.
#include "core/control/thermostat_estimate.h"

#include <gtest/gtest.h>

#include "core/common/units.h"
#include "core/model/heat_pump_model.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

constexpr int64_t kMidnight = 1609459200;  // 2021-01-01T00:00:00Z

TEST(SteadyThermostatEstimate, NeedsNothingWhenTheSunAndTheOutsideHoldTheReference) {
  const HouseConfig& house = testing::DefaultHouse();
  const SteadyThermostatEstimate estimate(house);
  const double reference_k = KelvinFromCelsius(21.0);
  EXPECT_EQ(estimate.ElectricPowerW(kMidnight, reference_k, KelvinFromCelsius(22.0), 0.0), 0.0);
  // The sun alone: U_a (T_ref - T_a) = s I at I = U_a * 2 K / s.
  const double solar =
      house.single_zone.ambient_conductance_w_per_k * 2.0 / house.single_zone.solar_gain_w;
  EXPECT_EQ(estimate.HeatPowerW(kMidnight, reference_k, reference_k - 2.0, solar * 1.01), 0.0);
}

TEST(SteadyThermostatEstimate, DrawsWhatTheHeatPumpCurveNeedsForTheSteadyLoss) {
  const HouseConfig& house = testing::DefaultHouse();
  const SteadyThermostatEstimate estimate(house);
  const double reference_k = KelvinFromCelsius(21.0), ambient_k = KelvinFromCelsius(-8.0);
  const double heat_w = estimate.HeatPowerW(kMidnight, reference_k, ambient_k, 0.0);
  EXPECT_NEAR(heat_w, house.single_zone.ambient_conductance_w_per_k * 29.0, 1e-9);
  const double electric_w = estimate.ElectricPowerW(kMidnight, reference_k, ambient_k, 0.0);
  // At the heating curve's supply, eq. 4.18 gives back the heat (the pump modulates here).
  const double supply_k = HeatingCurveSupplyK(RuleBasedOptions::CommissionedFor(house),
                                              house.heat_pump, reference_k, ambient_k, 0.0);
  const HeatPumpModel pump(house.heat_pump);
  const double cop = HeatPumpModel::CarnotCop(supply_k, ambient_k).value();
  ASSERT_GT(heat_w, pump.MinHeatPowerW(cop));
  ASSERT_LT(heat_w, pump.MaxHeatPowerW(cop));
  EXPECT_NEAR(pump.HeatPowerW(electric_w, cop), heat_w, 1e-6);
  // Colder costs more.
  EXPECT_GT(estimate.ElectricPowerW(kMidnight, reference_k, ambient_k - 3.0, 0.0), electric_w);
}

TEST(SteadyThermostatEstimate, CyclesAtTheLeastOutputBelowIt) {
  const HouseConfig& house = testing::DefaultHouse();
  const SteadyThermostatEstimate estimate(house);
  const double reference_k = KelvinFromCelsius(21.0), ambient_k = KelvinFromCelsius(18.0);
  const double heat_w = estimate.HeatPowerW(kMidnight, reference_k, ambient_k, 0.0);
  const double electric_w = estimate.ElectricPowerW(kMidnight, reference_k, ambient_k, 0.0);
  ASSERT_GT(electric_w, 0.0);
  ASSERT_LT(electric_w, house.heat_pump.electric_power_min_w) << "a mean below P_e,min: cycling";
  // The sun takes half the loss: half the time on at the same least output (the ambient
  // and the reference, so the curve's supply and the COP, are unchanged).
  const double half_w = electric_w / 2.0;
  const double solar = heat_w / 2.0 / house.single_zone.solar_gain_w;
  EXPECT_NEAR(estimate.ElectricPowerW(kMidnight, reference_k, ambient_k, solar), half_w, 1e-9);
}

TEST(SteadyThermostatEstimate, TheHousesLearntDailyGainsLowerIt) {
  HouseConfig house = testing::DefaultHouse();
  const double reference_k = KelvinFromCelsius(21.0), ambient_k = KelvinFromCelsius(0.0);
  const double without_w = SteadyThermostatEstimate(house).HeatPowerW(kMidnight + 19 * 3600,
                                                                      reference_k, ambient_k, 0.0);
  for (RoomConfig& room : house.rooms) room.daily_gains_w.assign(kDailyGainHours, 50.0);
  const double with_w = SteadyThermostatEstimate(house).HeatPowerW(kMidnight + 19 * 3600,
                                                                   reference_k, ambient_k, 0.0);
  EXPECT_NEAR(without_w - with_w, 50.0 * static_cast<double>(house.rooms.size()), 1e-6);
}

}  // namespace
}  // namespace heatmpc
