// Did the house follow? (core/control/following.h): a stuck valve, a pump that ignores its
// SG-Ready lock and a supply that misses its setpoint are reported only after the
// configured time, cleared by one matching sample (a valve: by a move), and a sample without
// data judges nothing.
#include "core/control/following.h"

#include <gtest/gtest.h>

#include "core/common/units.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

using testing::DefaultHouse;

constexpr int64_t kT0 = 1610000000;

Setpoints Commanded(const HouseConfig& h, bool on, double supply_c, bool open) {
  Setpoints sp;
  sp.heat_pump_on = on;
  sp.supply_temperature_k = supply_c + kZeroCelsiusInKelvin;
  sp.valves_open.assign(h.rooms.size(), open);
  return sp;
}

Measurement Sample(const HouseConfig& h, int64_t t) {
  Measurement m;
  m.time_s = t;
  m.room_temperature_k.assign(h.rooms.size(), std::nullopt);
  m.valves_open.assign(h.rooms.size(), std::nullopt);
  return m;
}

TEST(Following, AStuckValveIsReportedAfterTheConfiguredTimeAndClearedWhenItFollows) {
  HouseConfig h = DefaultHouse();
  h.actuation.following.not_following_after_s = 3600;
  const Setpoints sp = Commanded(h, true, 30.0, true);
  FollowingState state;
  for (int k = 0; k <= 3; ++k) {  // 0, 15, 30, 45 min: not yet
    Measurement m = Sample(h, kT0 + k * 900);
    m.valves_open.assign(h.rooms.size(), true);
    m.valves_open[6] = false;  // room 0.7 stays closed
    UpdateFollowing(h, sp, m, &state);
    EXPECT_TRUE(AllFollowing(state)) << k;
  }
  Measurement m = Sample(h, kT0 + 4 * 900);
  m.valves_open.assign(h.rooms.size(), true);
  m.valves_open[6] = false;
  UpdateFollowing(h, sp, m, &state);
  EXPECT_FALSE(AllFollowing(state));
  EXPECT_TRUE(state.actuators[6].not_following);
  EXPECT_EQ(state.actuators[6].actuator, "valve:" + h.rooms[6].id);
  EXPECT_NE(state.actuators[6].reason.find("closed for 60 min, commanded open"), std::string::npos)
      << state.actuators[6].reason;
  for (size_t i = 0; i < h.rooms.size(); ++i) {
    if (i != 6) {
      EXPECT_FALSE(state.actuators[i].not_following) << i;
    }
  }
  // The plan takes the valve as it is: closed.
  auto overrides = ValveOverrides(h, state);
  ASSERT_TRUE(overrides[6].has_value());
  EXPECT_FALSE(*overrides[6]);
  EXPECT_FALSE(overrides[0].has_value());

  // A sample without valve states judges nothing.
  UpdateFollowing(h, sp, Sample(h, kT0 + 5 * 900), &state);
  EXPECT_TRUE(state.actuators[6].not_following);
  // The plan takes it as it is and commands it closed: still not following (it has not moved).
  Setpoints planned_closed = sp;
  planned_closed.valves_open[6] = false;
  m = Sample(h, kT0 + 6 * 900);
  m.valves_open.assign(h.rooms.size(), true);
  m.valves_open[6] = false;
  UpdateFollowing(h, planned_closed, m, &state);
  EXPECT_TRUE(state.actuators[6].not_following);
  EXPECT_NE(state.actuators[6].reason.find("whatever it is commanded"), std::string::npos);
  // It moves (opens as commanded): it follows again.
  m = Sample(h, kT0 + 7 * 900);
  m.valves_open.assign(h.rooms.size(), true);
  UpdateFollowing(h, sp, m, &state);
  EXPECT_TRUE(AllFollowing(state));
  EXPECT_FALSE(ValveOverrides(h, state)[6].has_value());
}

// A plan that opens a room for 30 minutes at a time: a valve stuck closed is told to open
// for no 60 minutes in a row, but for 60 minutes in all after four openings. A working valve
// whose state is reported one slot late at every opening is never reported.
TEST(Following, AValveStuckClosedUnderShortOpeningsIsReportedOnTheTimeAddedUp) {
  HouseConfig h = DefaultHouse();
  h.actuation.following.not_following_after_s = 3600;
  FollowingState stuck, lagging;
  int64_t reported_s = -1;
  bool lagging_reported = false;
  bool previous_want = false;
  for (int k = 0; k < 48; ++k) {  // 12 h of quarters: open 2, closed 2, ...
    const bool want = (k / 2) % 2 == 0;
    const int64_t t = kT0 + k * 900;
    Measurement m = Sample(h, t);
    m.valves_open.assign(h.rooms.size(), false);
    m.valves_open[6] = false;  // stuck closed
    UpdateFollowing(h, Commanded(h, true, 30.0, want), m, &stuck);
    if (reported_s < 0 && stuck.actuators[6].not_following) reported_s = t;
    // The working valve: its first quarter of every opening still reads closed.
    Measurement late = Sample(h, t);
    late.valves_open.assign(h.rooms.size(), false);
    late.valves_open[6] = want && previous_want;
    UpdateFollowing(h, Commanded(h, true, 30.0, want), late, &lagging);
    lagging_reported = lagging_reported || lagging.actuators[6].not_following;
    previous_want = want;
  }
  // Each opening adds its two quarters (the very first only one: it starts the count), so
  // the 60 minutes are reached at the third opening, 2 h in.
  ASSERT_GE(reported_s, 0) << "never reported";
  EXPECT_EQ(reported_s, kT0 + 2 * 3600);
  // The run ends told closed: the valve is still judged by the state it is stuck in.
  EXPECT_NE(stuck.actuators[6].reason.find("closed for 705 min, whatever it is commanded"),
            std::string::npos)
      << stuck.actuators[6].reason;
  EXPECT_FALSE(lagging_reported) << lagging.actuators[6].reason;
  // The other rooms, told open or closed and always closed, were told open just as often:
  // they are "stuck" too, by the same rule (the test's houses report them closed).
  EXPECT_TRUE(stuck.actuators[0].not_following);
}

TEST(Following, APumpThatIgnoresItsSgReadyLockIsReported) {
  HouseConfig h = DefaultHouse();
  h.actuation.heat_pump = HeatPumpActuation::kSgReady;
  h.actuation.following.not_following_after_s = 1800;
  Setpoints off = Commanded(h, false, 30.0, false);
  off.actuation.sg_ready_state = 1;
  FollowingState state;
  for (int k = 0; k <= 2; ++k) {
    Measurement m = Sample(h, kT0 + k * 900);
    m.heat_pump_electric_power_w = 800.0;
    UpdateFollowing(h, off, m, &state);
  }
  const ActuatorFollowing& pump = state.actuators.back();
  EXPECT_EQ(pump.actuator, "heat_pump");
  EXPECT_TRUE(pump.not_following);
  EXPECT_NE(pump.reason.find("runs (800 W) for 30 min, commanded off (SG-Ready state 1)"),
            std::string::npos)
      << pump.reason;
  // In SG-Ready's normal state the pump decides by itself: never a mismatch.
  Setpoints normal = Commanded(h, true, 30.0, true);
  normal.actuation.sg_ready_state = 2;
  FollowingState fresh;
  for (int k = 0; k <= 8; ++k) {
    Measurement m = Sample(h, kT0 + k * 900);
    m.heat_pump_electric_power_w = 0.0;
    UpdateFollowing(h, normal, m, &fresh);
  }
  EXPECT_TRUE(AllFollowing(fresh));
}

// An enable-relay pump told to run stops by itself (its own curve met, a low load) and
// rests its minimum off-time (3 h) before it may start again: that is the pump protecting
// itself, not a fault. Idle while told to run counts only once the off-time has passed.
TEST(Following, APumpRestingItsOwnMinimumOffTimeIsNotReportedUntilItHasPassed) {
  HouseConfig h = DefaultHouse();
  h.actuation.heat_pump = HeatPumpActuation::kEnableRelay;
  h.actuation.following.not_following_after_s = 5400;
  h.heat_pump.min_off_time_s = 10800;
  const Setpoints on = Commanded(h, true, 30.0, true);
  FollowingState state;
  int64_t reported_s = -1;
  for (int k = 0; k <= 32; ++k) {  // runs for the first hour, then idle for 7 h
    const int64_t t = kT0 + k * 900;
    Measurement m = Sample(h, t);
    m.heat_pump_electric_power_w = k < 4 ? 900.0 : 0.0;
    UpdateFollowing(h, on, m, &state);
    if (reported_s < 0 && state.actuators.back().not_following) reported_s = t;
  }
  // Last seen running at k = 3 (45 min): resting until 3 h 45 min, then 90 min told to run.
  EXPECT_EQ(reported_s, kT0 + 2700 + 10800 + 5400);
  EXPECT_NE(state.actuators.back().reason.find("idle (0 W)"), std::string::npos)
      << state.actuators.back().reason;
  // Told off, idle: no mismatch whatever the off-time.
  FollowingState off_state;
  for (int k = 0; k <= 32; ++k) {
    Measurement m = Sample(h, kT0 + k * 900);
    m.heat_pump_electric_power_w = 0.0;
    UpdateFollowing(h, Commanded(h, false, 30.0, false), m, &off_state);
  }
  EXPECT_TRUE(AllFollowing(off_state));
}

TEST(Following, ASupplyBelowItsSetpointBeyondTheToleranceIsReportedAndALagIsNot) {
  HouseConfig h = DefaultHouse();
  h.actuation.following.not_following_after_s = 5400;
  h.actuation.following.supply_tolerance_k = 3.0;
  const Setpoints sp = Commanded(h, true, 33.0, true);
  FollowingState lag;
  for (int k = 0; k <= 12; ++k) {  // 2.5 K low for 3 h: inside the tolerance
    Measurement m = Sample(h, kT0 + k * 900);
    m.heat_pump_electric_power_w = 700.0;
    m.supply_temperature_k = 30.5 + kZeroCelsiusInKelvin;
    UpdateFollowing(h, sp, m, &lag);
  }
  EXPECT_TRUE(AllFollowing(lag));
  FollowingState low;
  for (int k = 0; k <= 6; ++k) {  // 27.8 C for 90 min
    Measurement m = Sample(h, kT0 + k * 900);
    m.heat_pump_electric_power_w = 700.0;
    m.supply_temperature_k = 27.8 + kZeroCelsiusInKelvin;
    UpdateFollowing(h, sp, m, &low);
  }
  const ActuatorFollowing& supply = low.actuators[h.rooms.size()];
  EXPECT_EQ(supply.actuator, "supply");
  EXPECT_TRUE(supply.not_following);
  EXPECT_EQ(supply.reason,
            "supply 27.8 C for 90 min, commanded 33.0 C: the pump may be making hot water, "
            "defrosting or at its power limit");
}

// SG-Ready's state 3 raises the pump's curve by 3 K, no more than the supply tolerance: a
// pump that ignores its relays and stays on its curve is told apart by being nearer the
// curve than the boosted supply; a healthy pump a little below the boost is not reported.
TEST(Following, APumpThatIgnoresItsSgReadyBoostIsReported) {
  HouseConfig h = DefaultHouse();
  h.actuation.heat_pump = HeatPumpActuation::kSgReady;
  h.actuation.heating_curve = {{-10.0, 34.0}, {10.0, 26.0}};
  h.actuation.sg_ready.state3_boost_k = 3.0;
  h.actuation.following.not_following_after_s = 5400;
  h.actuation.following.supply_tolerance_k = 3.0;
  const double outdoor_k = kZeroCelsiusInKelvin;  // curve 30 C, state 3 33 C
  Setpoints boost = Commanded(h, true, 33.0, true);
  boost.actuation.sg_ready_state = 3;
  auto run = [&](double supply_c, int samples) {
    FollowingState state;
    for (int k = 0; k < samples; ++k) {
      Measurement m = Sample(h, kT0 + k * 900);
      m.heat_pump_electric_power_w = 900.0;
      m.outdoor_temperature_k = outdoor_k;
      m.supply_temperature_k = supply_c + kZeroCelsiusInKelvin;
      UpdateFollowing(h, boost, m, &state);
    }
    return state;
  };
  const FollowingState healthy = run(32.2, 13);  // 0.8 K short of the boost for 3 h
  EXPECT_TRUE(AllFollowing(healthy));
  const FollowingState ignoring = run(30.1, 7);  // on its own curve for 90 min
  const ActuatorFollowing& supply = ignoring.actuators[h.rooms.size()];
  EXPECT_TRUE(supply.not_following);
  EXPECT_EQ(supply.reason,
            "supply 30.1 C for 90 min, commanded 33.0 C: the pump may ignore its SG-Ready relays "
            "(its own curve gives 30.0 C) or be making hot water or defrosting");
  EXPECT_FALSE(run(30.1, 6).actuators[h.rooms.size()].not_following);  // 75 min: not yet
}

}  // namespace
}  // namespace heatmpc
