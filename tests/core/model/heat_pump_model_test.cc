#include "core/model/heat_pump_model.h"

#include <gtest/gtest.h>

#include "core/common/units.h"
#include "core/estimation/single_zone_kf.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

// Thesis Table 4.3 and section 4.3.3: T_a 0 C, T_out 35 C, T_in 25 C, q_tot 0.0648 kg/s
// gives P_e = 809.1 W; T_in q_tot 1 % higher gives 535.2 W.
TEST(HeatPumpModel, ReproducesThesisTable43Example) {
  const HouseConfig& house = testing::DefaultHouse();
  HeatPumpModel hp(house.heat_pump);
  const double t_a = KelvinFromCelsius(0.0), t_out = KelvinFromCelsius(35.0);
  const double t_in = KelvinFromCelsius(25.0), q_tot = 0.0648, c = 4182.0;
  const double cop_carnot = *HeatPumpModel::CarnotCop(t_out, t_a);
  EXPECT_NEAR(t_in * q_tot, 19.32, 0.005);

  const double p_h = HeatPowerFromWaterW(c, q_tot, t_out, t_in);
  StatusOr<double> p_e = hp.ElectricPowerForHeatW(p_h, cop_carnot);
  ASSERT_TRUE(p_e.ok());
  EXPECT_NEAR(*p_e, 809.1, 0.05);

  // The thesis prints the raised product rounded to 19.51; its 535.2 W comes from the
  // unrounded 1.01 * T_in q_tot (the rounded value would give 539.8 W).
  const double p_h_plus = c * (q_tot * t_out - 1.01 * t_in * q_tot);
  StatusOr<double> p_e_plus = hp.ElectricPowerForHeatW(p_h_plus, cop_carnot);
  ASSERT_TRUE(p_e_plus.ok());
  EXPECT_NEAR(*p_e_plus, 535.2, 0.05);
}

TEST(HeatPumpModel, InverseUndoesForwardModelOverTheOperatingRange) {
  HeatPumpModel hp(testing::DefaultHouse().heat_pump);
  for (double t_a_c : {-15.0, -5.0, 0.0, 10.0}) {
    for (double t_out_c : {20.0, 27.5, 35.0}) {
      const double cop =
          *HeatPumpModel::CarnotCop(KelvinFromCelsius(t_out_c), KelvinFromCelsius(t_a_c));
      for (double p_e = 250.0; p_e <= 1500.0; p_e += 125.0) {
        StatusOr<double> back = hp.ElectricPowerForHeatW(hp.HeatPowerW(p_e, cop), cop);
        ASSERT_TRUE(back.ok());
        EXPECT_NEAR(*back, p_e, 1e-7 * p_e);
      }
    }
  }
}

TEST(HeatPumpModel, OperateTurnsOffBelowMinimumAndSaturatesAtMaximum) {
  HeatPumpModel hp(testing::DefaultHouse().heat_pump);
  const double cop = *HeatPumpModel::CarnotCop(KelvinFromCelsius(30.0), KelvinFromCelsius(0.0));
  const double min_heat = hp.MinHeatPowerW(cop), max_heat = hp.MaxHeatPowerW(cop);
  EXPECT_LT(min_heat, max_heat);

  auto off = hp.Operate(0.9 * min_heat, cop);
  EXPECT_EQ(off.regime, HeatPumpModel::Regime::kOff);
  EXPECT_EQ(off.electric_power_w, 0.0);
  EXPECT_EQ(off.heat_power_w, 0.0);

  auto mid = hp.Operate(0.5 * (min_heat + max_heat), cop);
  EXPECT_EQ(mid.regime, HeatPumpModel::Regime::kModulating);
  EXPECT_NEAR(mid.heat_power_w, 0.5 * (min_heat + max_heat), 1e-6);
  EXPECT_GT(mid.cop, 1.0);

  auto top = hp.Operate(2.0 * max_heat, cop);
  EXPECT_EQ(top.regime, HeatPumpModel::Regime::kAtMaximum);
  EXPECT_EQ(top.electric_power_w, 1500.0);
  EXPECT_NEAR(top.heat_power_w, max_heat, 1e-9);
}

TEST(HeatPumpModel, CarnotCopRejectsSupplyNotAboveAmbient) {
  EXPECT_FALSE(HeatPumpModel::CarnotCop(300.0, 300.0).ok());
  EXPECT_FALSE(HeatPumpModel::CarnotCop(290.0, 300.0).ok());
  EXPECT_NEAR(*HeatPumpModel::CarnotCop(308.15, 273.15), 308.15 / 35.0, 1e-12);
}

TEST(HeatPumpModel, HeatAboveTheCurveIsAnError) {
  HeatPumpModel hp(testing::DefaultHouse().heat_pump);
  EXPECT_FALSE(hp.ElectricPowerForHeatW(1e6, 8.0).ok());
}

}  // namespace
}  // namespace heatmpc
