// Every path that issues setpoints fills Setpoints::actuation for the house's profile: the
// control loop's MPC step, its rule-based fallback, its fail-safe step, frost-safe heating
// and the rule-based baseline.
#include <gtest/gtest.h>

#include <cmath>

#include "core/common/units.h"
#include "core/control/actuation.h"
#include "core/control/control_loop.h"
#include "core/control/frost_safe.h"
#include "core/control/rule_based_controller.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

constexpr int64_t kT0 = 1609459200;  // 2021-01-01T00:00:00Z

HouseConfig SgReadyThermostatHouse() {
  HouseConfig h = testing::DefaultHouse();
  h.actuation.heat_pump = HeatPumpActuation::kSgReady;
  h.actuation.valves = ValveActuation::kRoomThermostats;
  h.actuation.heating_curve = {{-12.0, 35.0}, {15.0, 24.0}};
  return h;
}

ControlStepInputs Inputs(int64_t t, double room_c) {
  const int n = static_cast<int>(testing::DefaultHouse().rooms.size());
  ControlStepInputs in;
  in.time_s = t;
  in.measurement.time_s = t;
  in.measurement.room_temperature_k.assign(n, KelvinFromCelsius(room_c));
  in.measurement.outdoor_temperature_k = KelvinFromCelsius(0.0);
  in.measurement.solar_irradiance_w_m2 = 0.0;
  in.references_k.assign(n, KelvinFromCelsius(21.0));
  return in;
}

// The commands are those of the profile for what the setpoints say.
void ExpectCommandsOf(const HouseConfig& house, const Setpoints& s) {
  const ActuationCommands& c = s.actuation;
  ASSERT_TRUE(c.sg_ready_state.has_value());
  EXPECT_FALSE(c.supply_setpoint_k.has_value());
  if (!s.heat_pump_on) {
    EXPECT_EQ(*c.sg_ready_state, 1);
  } else {
    EXPECT_GE(*c.sg_ready_state, 2);
  }
  ASSERT_EQ(c.thermostat_target_k.size(), house.rooms.size());
  EXPECT_TRUE(c.relay_on.empty());
  for (size_t i = 0; i < house.rooms.size(); ++i) {
    const bool open = i < s.valves_open.size() && s.valves_open[i];
    EXPECT_EQ(c.thermostat_target_k[i] > KelvinFromCelsius(21.0), open) << "room " << i;
  }
}

TEST(ActuationPaths, ControlLoopMpcFallbackAndFailSafeStepsCarryCommands) {
  const HouseConfig house = SgReadyThermostatHouse();
  for (bool use_mpc : {true, false}) {
    SCOPED_TRACE(use_mpc ? "mpc" : "fallback");
    ControlLoopOptions options;
    options.use_mpc = use_mpc;
    auto loop = ControlLoop::Create(house, options);
    ASSERT_TRUE(loop.ok()) << loop.status().message();
    ControlLoopState state = (*loop)->InitialState(kT0);
    for (int k = 0; k < 3; ++k) {
      auto r = (*loop)->Step(Inputs(kT0 + k * 900, 19.5), &state);
      ASSERT_TRUE(r.ok()) << r.status().message();
      ExpectCommandsOf(house, r->setpoints);
      EXPECT_EQ(state.last_setpoints.actuation.sg_ready_state,
                r->setpoints.actuation.sg_ready_state);
    }
    auto safe = (*loop)->FailSafeStep(Inputs(kT0 + 3 * 900, 19.5), &state, "test");
    ASSERT_TRUE(safe.ok());
    ExpectCommandsOf(house, safe->setpoints);
  }
}

TEST(ActuationPaths, FrostSafeAndTheBaselineCarryCommands) {
  const HouseConfig house = SgReadyThermostatHouse();
  FrostSafeInputs in;
  in.slot_s = kT0;
  in.room_temperature_k.assign(house.rooms.size(), KelvinFromCelsius(14.0));
  in.outdoor_temperature_k = KelvinFromCelsius(-5.0);
  const Setpoints frost = FrostSafeSetpoints(house, in, "stale");
  EXPECT_TRUE(frost.heat_pump_on);
  ASSERT_TRUE(frost.actuation.sg_ready_state.has_value());
  // Frost-safe targets are built around the frost reference, not the comfort one.
  ASSERT_EQ(frost.actuation.thermostat_target_k.size(), house.rooms.size());
  EXPECT_NEAR(
      frost.actuation.thermostat_target_k[0],
      KelvinFromCelsius(house.operation.frost_reference_c) + (frost.valves_open[0] ? 3.0 : -3.0),
      1e-9);

  RuleBasedController rbc(house, RuleBasedOptions::CommissionedFor(house));
  Measurement m = Inputs(kT0, 19.0).measurement;
  const Setpoints s =
      rbc.Step(kT0, m, {}, std::vector<double>(house.rooms.size(), KelvinFromCelsius(21.0)));
  ExpectCommandsOf(house, s);
}

}  // namespace
}  // namespace heatmpc
