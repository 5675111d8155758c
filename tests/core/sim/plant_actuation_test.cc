// The plant twin's installation hardware: it executes Setpoints::actuation for the house's
// profile (pump on its own curve with offset, SG-Ready, enable relay; room thermostats),
// and its faults (a valve stuck closed, a pump that ignores SG-Ready).
#include <gtest/gtest.h>

#include <cmath>

#include "core/common/units.h"
#include "core/control/actuation.h"
#include "core/sim/plant.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

constexpr int64_t kStart = 1609459200;  // 2021-01-01T00:00:00Z
const PlantEnvironment kEnv{KelvinFromCelsius(1.5), 0.0, std::nullopt};

HouseConfig HouseWith(HeatPumpActuation pump, ValveActuation valves = ValveActuation::kRelays) {
  HouseConfig h = testing::DefaultHouse();
  h.actuation.heat_pump = pump;
  h.actuation.valves = valves;
  h.actuation.heating_curve = {{-12.0, 35.0}, {15.0, 24.0}};  // 29.5 C at 1.5 C
  return h;
}

Plant MakePlant(const HouseConfig& house, PlantOptions options = {}) {
  options.parameter_perturbation = 0.0;
  StatusOr<Plant> plant = Plant::Create(house, options, kStart, 2);
  EXPECT_TRUE(plant.ok()) << plant.status().message();
  return std::move(plant).value();
}

// Setpoints whose plain fields say one thing and whose commands another, so that the test
// sees which of them the plant executes.
Setpoints Commanded(const HouseConfig& house, ActuationCommands commands) {
  Setpoints s;
  s.heat_pump_on = false;  // the plain setpoints say off with every valve closed
  s.supply_temperature_k = KelvinFromCelsius(20.0);
  s.valves_open.assign(house.rooms.size(), false);
  s.actuation = std::move(commands);
  return s;
}

ActuationCommands AllRelays(const HouseConfig& house) {
  ActuationCommands c;
  c.relay_on.assign(house.rooms.size(), true);
  return c;
}

// The first `open` circuits open. Three are a load the pump meets at every SG-Ready state's
// supply (with all eleven open it runs at full power and its supply is capacity-bound, the
// same in 2-4); at a low supply it needs six, or its minimum output overshoots the target.
ActuationCommands FirstRelays(const HouseConfig& house, int open = 3) {
  ActuationCommands c;
  c.relay_on.assign(house.rooms.size(), false);
  for (int i = 0; i < open; ++i) c.relay_on[i] = true;
  return c;
}

// Mean supply over the second hour of running with the commands held.
double SettledSupplyC(Plant& plant, const Setpoints& s, bool* ran) {
  *ran = false;
  double sum = 0.0;
  for (int k = 0; k < 120; ++k) {
    const PlantStepResult r = plant.Step(s, kEnv);
    *ran = *ran || r.compressor_on;
    if (k >= 60) sum += r.supply_temperature_k;
  }
  return CelsiusFromKelvin(sum / 60.0);
}

TEST(PlantActuation, SgReadyStatesLockRunTheCurveAndBoostIt) {
  const HouseConfig house = HouseWith(HeatPumpActuation::kSgReady);
  double supply_c[5] = {0, 0, 0, 0, 0};
  for (int state = 1; state <= 4; ++state) {
    Plant plant = MakePlant(house);
    ActuationCommands c = FirstRelays(house);
    c.sg_ready_state = state;
    bool ran = false;
    supply_c[state] = SettledSupplyC(plant, Commanded(house, c), &ran);
    EXPECT_EQ(ran, state != 1) << "state " << state;
  }
  // Curve 29.5 C at 1.5 C outdoors, boosts 3 and 6 K, the last capped at the pump's 35 C.
  EXPECT_NEAR(supply_c[2], 29.5, 0.2);
  EXPECT_NEAR(supply_c[3], 32.5, 0.2);
  EXPECT_NEAR(supply_c[4], 35.0, 0.2);
}

TEST(PlantActuation, APumpThatIgnoresSgReadyRunsItsCurveWhateverItIsTold) {
  const HouseConfig house = HouseWith(HeatPumpActuation::kSgReady);
  PlantOptions faulty;
  faulty.ignores_sg_ready = true;
  Plant plant = MakePlant(house, faulty);
  Plant normal = MakePlant(house);
  ActuationCommands c = FirstRelays(house);
  c.sg_ready_state = 1;  // lock
  bool ran = false, normal_ran = true;
  SettledSupplyC(plant, Commanded(house, c), &ran);
  SettledSupplyC(normal, Commanded(house, c), &normal_ran);
  EXPECT_TRUE(ran);
  EXPECT_FALSE(normal_ran);
  c.sg_ready_state = 4;
  Plant boosted = MakePlant(house), ignoring = MakePlant(house, faulty);
  EXPECT_NEAR(SettledSupplyC(boosted, Commanded(house, c), &ran), 35.0, 0.2);
  EXPECT_NEAR(SettledSupplyC(ignoring, Commanded(house, c), &ran), 29.5, 0.2);
}

TEST(PlantActuation, CurveOffsetMovesTheSupplyAndEnableSwitchesThePump) {
  const HouseConfig house = HouseWith(HeatPumpActuation::kHeatingCurveOffset);
  ActuationCommands c = FirstRelays(house, 6);
  c.heat_pump_enable = true;
  c.curve_offset_k = -4.0;
  Plant low = MakePlant(house);
  bool ran = false;
  const double low_c = SettledSupplyC(low, Commanded(house, c), &ran);
  EXPECT_TRUE(ran);
  c.curve_offset_k = 0.0;
  Plant curve = MakePlant(house);
  const double curve_c = SettledSupplyC(curve, Commanded(house, c), &ran);
  EXPECT_NEAR(low_c, 25.5, 0.3);
  EXPECT_NEAR(curve_c, 29.5, 0.2);
  c.heat_pump_enable = false;
  Plant off = MakePlant(house);
  SettledSupplyC(off, Commanded(house, c), &ran);
  EXPECT_FALSE(ran);
  // Without the profile the same Setpoints are executed as plain setpoints: off.
  Plant plain = MakePlant(testing::DefaultHouse());
  c.heat_pump_enable = true;
  SettledSupplyC(plain, Commanded(house, c), &ran);
  EXPECT_FALSE(ran);
}

TEST(PlantActuation, EnableRelayRunsTheOwnCurve) {
  const HouseConfig house = HouseWith(HeatPumpActuation::kEnableRelay);
  ActuationCommands c = FirstRelays(house);
  c.heat_pump_enable = true;
  Setpoints s = Commanded(house, c);
  s.supply_temperature_k = KelvinFromCelsius(35.0);  // ignored: the pump has no such input
  Plant plant = MakePlant(house);
  bool ran = false;
  const double supply_c = SettledSupplyC(plant, s, &ran);
  EXPECT_TRUE(ran);
  EXPECT_NEAR(supply_c, 29.5, 0.2);
}

TEST(PlantActuation, RoomThermostatsFollowTheirTargetWithADeadband) {
  HouseConfig house =
      HouseWith(HeatPumpActuation::kSupplySetpoint, ValveActuation::kRoomThermostats);
  house.actuation.room_thermostats.deadband_k = 0.5;
  Plant plant = MakePlant(house);
  const double room_k = plant.room_temperatures_k()(0);
  ActuationCommands c;
  c.heat_pump_enable = true;
  c.supply_setpoint_k = KelvinFromCelsius(30.0);
  // Room 0 far below its target opens, room 1 far above closes; room 2 inside the
  // deadband keeps its (initially closed) valve.
  c.thermostat_target_k.assign(house.rooms.size(), room_k - 3.0);
  c.thermostat_target_k[0] = room_k + 3.0;
  c.thermostat_target_k[2] = plant.room_temperatures_k()(2);
  const PlantStepResult r = plant.Step(Commanded(house, c), kEnv);
  const Measurement m = plant.Measure(kEnv.outdoor_temperature_k, 0.0);
  EXPECT_TRUE(*m.valves_open[0]);
  EXPECT_FALSE(*m.valves_open[1]);
  EXPECT_FALSE(*m.valves_open[2]);
  EXPECT_TRUE(r.compressor_on);
  // Targets back inside the deadband of room 0: it keeps heating (hysteresis).
  c.thermostat_target_k[0] = room_k;
  plant.Step(Commanded(house, c), kEnv);
  EXPECT_TRUE(*plant.Measure(kEnv.outdoor_temperature_k, 0.0).valves_open[0]);
  c.thermostat_target_k[0] = room_k - 3.0;
  plant.Step(Commanded(house, c), kEnv);
  EXPECT_FALSE(*plant.Measure(kEnv.outdoor_temperature_k, 0.0).valves_open[0]);
}

TEST(PlantActuation, AValveStuckClosedTakesNoHeat) {
  const HouseConfig house = HouseWith(HeatPumpActuation::kEnableRelay);
  PlantOptions faulty;
  faulty.stuck_closed_valves = {{3, kStart + 1800}};
  Plant plant = MakePlant(house, faulty);
  ActuationCommands c = AllRelays(house);
  c.heat_pump_enable = true;
  for (int k = 0; k < 30; ++k) plant.Step(Commanded(house, c), kEnv);
  EXPECT_TRUE(*plant.Measure(kEnv.outdoor_temperature_k, 0.0).valves_open[3]);
  for (int k = 0; k < 30; ++k) plant.Step(Commanded(house, c), kEnv);
  const Measurement m = plant.Measure(kEnv.outdoor_temperature_k, 0.0);
  EXPECT_FALSE(*m.valves_open[3]);
  EXPECT_TRUE(*m.valves_open[4]);
  PlantOptions bad;
  bad.stuck_closed_valves = {{-1, 0}};
  EXPECT_FALSE(Plant::Create(house, bad, kStart, 1).ok());
}

}  // namespace
}  // namespace heatmpc
