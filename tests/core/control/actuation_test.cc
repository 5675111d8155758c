// Translation of setpoints into each profile's commands, the supplies each profile can
// deliver, and the comfort MPC planning only those.
#include "core/control/actuation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/common/units.h"
#include "core/control/comfort_mpc.h"
#include "core/reference/comfort_instances.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

// bk2020 (pump 20-35 C) with a curve 35 C at -12 C and 24 C at 15 C outdoors.
HouseConfig HouseWith(HeatPumpActuation pump, ValveActuation valves = ValveActuation::kRelays) {
  HouseConfig h = testing::DefaultHouse();
  h.actuation.heat_pump = pump;
  h.actuation.valves = valves;
  h.actuation.heating_curve = {{-12.0, 35.0}, {15.0, 24.0}};
  return h;
}

Setpoints On(double supply_c, int rooms) {
  Setpoints s;
  s.heat_pump_on = true;
  s.supply_temperature_k = KelvinFromCelsius(supply_c);
  s.valves_open.assign(rooms, false);
  s.valves_open[0] = true;
  return s;
}

// At 1.5 C outdoors the curve gives 35 - 11 * 13.5 / 27 = 29.5 C.
const double kOutdoorK = KelvinFromCelsius(1.5);
const double kCurveC = 29.5;

TEST(Actuation, SupplySetpointIsTodaysOutput) {
  const HouseConfig h = HouseWith(HeatPumpActuation::kSupplySetpoint);
  const Setpoints s = On(27.3, 11);
  const ActuationCommands c = TranslateSetpoints(h, s, kOutdoorK, {});
  EXPECT_EQ(c.heat_pump_enable, true);
  EXPECT_DOUBLE_EQ(*c.supply_setpoint_k, s.supply_temperature_k);
  EXPECT_EQ(c.relay_on, s.valves_open);
  EXPECT_FALSE(c.curve_offset_k || c.sg_ready_state);
  EXPECT_TRUE(c.thermostat_target_k.empty());
  EXPECT_FALSE(AllowedSupply(h, kOutdoorK).restricted);
}

TEST(Actuation, CurveOffsetIsTheNearestStepInsideTheRange) {
  HouseConfig h = HouseWith(HeatPumpActuation::kHeatingCurveOffset);
  h.actuation.curve_offset = {-4.0, 3.0, 2.0};  // offsets -4, -2, 0, 2
  ActuationCommands c = TranslateSetpoints(h, On(kCurveC - 2.7, 11), kOutdoorK, {});
  EXPECT_NEAR(*c.curve_offset_k, -2.0, 1e-12);
  EXPECT_NEAR(*c.curve_supply_k, KelvinFromCelsius(kCurveC - 2.0), 1e-9);
  EXPECT_EQ(c.heat_pump_enable, true);
  c = TranslateSetpoints(h, On(kCurveC + 5.0, 11), kOutdoorK, {});
  EXPECT_NEAR(*c.curve_offset_k, 2.0, 1e-12);  // 3 K is not a multiple of the step
  Setpoints off = On(30.0, 11);
  off.heat_pump_on = false;
  c = TranslateSetpoints(h, off, kOutdoorK, {});
  EXPECT_NEAR(*c.curve_offset_k, -4.0, 1e-12);  // off: the lowest offset, disabled
  EXPECT_EQ(c.heat_pump_enable, false);

  // The comfort layer's choices: the grid at this outdoor temperature, capped at 35 C.
  const SupplyChoices allowed = AllowedSupply(h, kOutdoorK);
  ASSERT_TRUE(allowed.restricted);
  ASSERT_EQ(allowed.choices_k.size(), 4u);  // 25.5, 27.5, 29.5, 31.5 C
  EXPECT_NEAR(allowed.lower_k, KelvinFromCelsius(25.5), 1e-9);
  EXPECT_NEAR(allowed.upper_k, KelvinFromCelsius(31.5), 1e-9);
  h.actuation.curve_offset = {-10.0, 10.0, 1.0};
  const SupplyChoices capped = AllowedSupply(h, kOutdoorK);
  EXPECT_NEAR(capped.upper_k, KelvinFromCelsius(34.5), 1e-9);  // 29.5 + 6 is above 35 C
  EXPECT_NEAR(capped.lower_k, KelvinFromCelsius(20.5), 1e-9);  // 29.5 - 9
}

TEST(Actuation, SgReadyStateFollowsThePlannedSupply) {
  HouseConfig h = HouseWith(HeatPumpActuation::kSgReady);  // boosts 3 and 6 K
  EXPECT_EQ(TranslateSetpoints(h, On(kCurveC, 11), kOutdoorK, {}).sg_ready_state, 2);
  EXPECT_EQ(TranslateSetpoints(h, On(kCurveC + 3.2, 11), kOutdoorK, {}).sg_ready_state, 3);
  EXPECT_EQ(TranslateSetpoints(h, On(kCurveC + 5.0, 11), kOutdoorK, {}).sg_ready_state, 4);
  Setpoints off = On(30.0, 11);
  off.heat_pump_on = false;
  EXPECT_EQ(TranslateSetpoints(h, off, kOutdoorK, {}).sg_ready_state, 1);
  const SupplyChoices allowed = AllowedSupply(h, kOutdoorK);
  ASSERT_EQ(allowed.choices_k.size(), 3u);  // 29.5, 32.5 and 35.5 capped at 35 C
  EXPECT_NEAR(allowed.choices_k[2], KelvinFromCelsius(35.0), 1e-9);
  h.actuation.sg_ready.lock_allowed = false;
  h.actuation.sg_ready.state4_allowed = false;
  const ActuationCommands c = TranslateSetpoints(h, off, kOutdoorK, {});
  EXPECT_EQ(c.sg_ready_state, 2);  // no lock: normal operation with every circuit closed
  EXPECT_EQ(c.relay_on, std::vector<bool>(11, false));
  EXPECT_EQ(TranslateSetpoints(h, On(kCurveC + 6.0, 11), kOutdoorK, {}).sg_ready_state, 3);
  EXPECT_EQ(AllowedSupply(h, kOutdoorK).choices_k.size(), 2u);
}

TEST(Actuation, EnableRelayRunsTheCurve) {
  const HouseConfig h = HouseWith(HeatPumpActuation::kEnableRelay);
  const ActuationCommands c = TranslateSetpoints(h, On(22.0, 11), kOutdoorK, {});
  EXPECT_EQ(c.heat_pump_enable, true);
  EXPECT_FALSE(c.supply_setpoint_k);
  const SupplyChoices allowed = AllowedSupply(h, kOutdoorK);
  ASSERT_EQ(allowed.choices_k.size(), 1u);
  EXPECT_NEAR(allowed.choices_k[0], KelvinFromCelsius(kCurveC), 1e-9);
}

TEST(Actuation, ThermostatTargetsShiftAroundTheReferenceInsideTheirRange) {
  HouseConfig h = HouseWith(HeatPumpActuation::kSupplySetpoint, ValveActuation::kRoomThermostats);
  h.actuation.room_thermostats.target_max_c = 23.0;
  std::vector<double> refs(11, KelvinFromCelsius(21.0));
  refs[1] = KelvinFromCelsius(6.0);
  Setpoints s = On(30.0, 11);
  s.valves_open[1] = true;
  const ActuationCommands c = TranslateSetpoints(h, s, kOutdoorK, refs);
  ASSERT_EQ(c.thermostat_target_k.size(), 11u);
  EXPECT_NEAR(c.thermostat_target_k[0], KelvinFromCelsius(23.0), 1e-9);  // 24 clamped
  EXPECT_NEAR(c.thermostat_target_k[1], KelvinFromCelsius(9.0), 1e-9);   // 6 + 3
  EXPECT_NEAR(c.thermostat_target_k[2], KelvinFromCelsius(18.0), 1e-9);  // closed: 21 - 3
  refs[3] = NAN;
  EXPECT_NEAR(TranslateSetpoints(h, s, kOutdoorK, refs).thermostat_target_k[3],
              KelvinFromCelsius(h.comfort.default_reference_c - 3.0), 1e-9);
  EXPECT_TRUE(c.relay_on.empty());
}

// The comfort MPC given a discrete set applies one of its members now and plans the rest of
// the horizon inside the set's range; the same inputs without a set stay as they were.
TEST(Actuation, ComfortMpcPlansOnlyWhatTheProfileDelivers) {
  HouseConfig house = testing::DefaultHouse();
  house.comfort_mpc.time_budget_ms = 1e9;
  const ComfortMpc mpc = *ComfortMpc::Create(house);
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    ComfortMpcInputs in = MakeRandomComfortInputs(mpc, seed);
    in.min_first_supply_k = 0.0;
    const ComfortMpcResult free = *mpc.Solve(in);
    const std::vector<double> choices = {KelvinFromCelsius(23.0), KelvinFromCelsius(26.5),
                                         KelvinFromCelsius(30.0)};
    in.supply_lower_k = choices.front();
    in.supply_upper_k = choices.back();
    in.first_supply_choices_k = choices;
    const ComfortMpcResult r = *mpc.Solve(in);
    bool member = false;
    for (double c : choices) member = member || std::abs(r.supply_temperature_k(0) - c) < 1e-9;
    EXPECT_TRUE(member) << r.supply_temperature_k(0);
    for (int l = 1; l < r.supply_temperature_k.size(); ++l) {
      EXPECT_GE(r.supply_temperature_k(l), choices.front() - 1e-9);
      EXPECT_LE(r.supply_temperature_k(l), choices.back() + 1e-9);
    }
    // No other member does better for the valves chosen: pin each and compare (a member
    // that cannot keep P_h >= 0 for them is not delivered at all: the result then is not
    // pinned).
    for (double c : choices) {
      ComfortMpcInputs pinned = in;
      pinned.first_supply_choices_k = {c};
      const ComfortMpcResult other = *mpc.Solve(pinned);
      if (other.valves_open == r.valves_open &&
          std::abs(other.supply_temperature_k(0) - c) < 1e-9) {
        EXPECT_LE(r.objective, other.objective + 1e-9 * std::abs(other.objective));
      }
    }
    // A restriction costs: the free optimum is at least as good.
    EXPECT_LE(free.objective, r.objective + 1e-9);
    // A single choice (enable relay) pins every step of the range to it.
    in.supply_lower_k = in.supply_upper_k = choices[1];
    in.first_supply_choices_k = {choices[1]};
    const ComfortMpcResult one = *mpc.Solve(in);
    EXPECT_NEAR(one.supply_temperature_k.minCoeff(), choices[1], 1e-9);
    EXPECT_NEAR(one.supply_temperature_k.maxCoeff(), choices[1], 1e-9);
  }
}

}  // namespace
}  // namespace heatmpc
