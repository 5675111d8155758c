// The excitation day in the control loop: the schedule's valves inside the comfort band,
// frost-safe heating first.
#include <gtest/gtest.h>

#include <algorithm>

#include "core/common/units.h"
#include "core/control/control_loop.h"
#include "core/control/excitation_schedule.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

constexpr int64_t kT0 = 1609459200;  // 2021-01-01T00:00:00Z
constexpr int64_t kSlot = 900;

std::unique_ptr<ControlLoop> MakeLoop() {
  // Without the MPC layers: the excitation day does not use them, and a step outside it
  // gives the rule-based fallback, which tells the two apart.
  ControlLoopOptions options;
  options.use_mpc = false;
  auto loop = ControlLoop::Create(testing::DefaultHouse(), options);
  EXPECT_TRUE(loop.ok()) << loop.status().message();
  return std::move(loop).value();
}

int Rooms() { return static_cast<int>(testing::DefaultHouse().rooms.size()); }

ControlStepInputs Inputs(int64_t t, const std::vector<double>& rooms_c,
                         std::optional<int64_t> excitation_start_s) {
  ControlStepInputs in;
  in.time_s = t;
  in.measurement.time_s = t;
  for (double c : rooms_c) in.measurement.room_temperature_k.push_back(KelvinFromCelsius(c));
  in.measurement.outdoor_temperature_k = KelvinFromCelsius(0.0);
  in.measurement.solar_irradiance_w_m2 = 0.0;
  in.references_k.assign(rooms_c.size(), KelvinFromCelsius(21.0));
  in.excitation_start_s = excitation_start_s;
  return in;
}

TEST(ExcitationControl, FollowsTheScheduleInsideTheBandAllDayThenStops) {
  auto loop = MakeLoop();
  const int n = Rooms();
  const ExcitationSchedule day(testing::DefaultHouse().id, n, kT0, kSlot);
  ControlLoopState state = loop->InitialState(kT0);
  const std::vector<double> at_reference(n, 21.0);
  for (int j = 0; j < day.slots(); ++j) {
    const int64_t t = kT0 + j * kSlot;
    auto r = loop->Step(Inputs(t, at_reference, kT0), &state);
    ASSERT_TRUE(r.ok()) << r.status().message();
    ASSERT_EQ(r->setpoints.source, SetpointSource::kExcitation)
        << "slot " << j << ": " << r->setpoints.reason;
    EXPECT_EQ(r->setpoints.valves_open, day.ValvesOpen(t)) << "slot " << j;
    EXPECT_TRUE(r->setpoints.heat_pump_on) << "slot " << j;
    const auto& h = testing::DefaultHouse().heat_pump;
    EXPECT_GE(r->setpoints.supply_temperature_k, KelvinFromCelsius(h.supply_temperature_min_c));
    EXPECT_LE(r->setpoints.supply_temperature_k, KelvinFromCelsius(h.supply_temperature_max_c));
  }
  // The day is over: the usual controller (here the rule-based fallback) again; rooms at
  // their reference open no valve.
  auto after = loop->Step(Inputs(kT0 + 86400, at_reference, kT0), &state);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(after->setpoints.source, SetpointSource::kFallback);
}

TEST(ExcitationControl, TheComfortGuardHeatsAColdRoomAndClosesAWarmOne) {
  auto loop = MakeLoop();
  const int n = Rooms();
  const ExcitationSchedule day(testing::DefaultHouse().id, n, kT0, kSlot);
  // At the day's first slot one room is open: make it warm, and a closed one cold.
  const std::vector<bool> scheduled = day.ValvesOpen(kT0);
  const int open_room = day.OpeningOrder()[0];
  const int closed_room = day.OpeningOrder()[1];  // opens a few slots later
  ASSERT_TRUE(scheduled[open_room]);
  ASSERT_FALSE(scheduled[closed_room]);
  std::vector<double> rooms_c(n, 21.0);
  // The guard acts half of each side of the band (0.5 K cold, 1.5 K warm) before its bound.
  rooms_c[open_room] = 21.8;    // above reference + 0.75 K
  rooms_c[closed_room] = 20.4;  // below reference - 0.25 K
  ControlLoopState state = loop->InitialState(kT0);
  auto r = loop->Step(Inputs(kT0, rooms_c, kT0), &state);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->setpoints.source, SetpointSource::kExcitation);
  EXPECT_FALSE(r->setpoints.valves_open[open_room]) << "a warm room is closed";
  EXPECT_TRUE(r->setpoints.valves_open[closed_room]) << "a cold room gets heat";
  EXPECT_TRUE(r->setpoints.heat_pump_on);
  const bool noted = std::any_of(r->notes.begin(), r->notes.end(), [&](const std::string& s) {
    return s.find("comfort guard heats") != std::string::npos &&
           s.find(testing::DefaultHouse().rooms[closed_room].id) != std::string::npos;
  });
  EXPECT_TRUE(noted);
}

TEST(ExcitationControl, TooFewOpenRoomsForTheMinimumOutputOpenMoreOrStopTheHeatPump) {
  auto loop = MakeLoop();
  const int n = Rooms();
  const ExcitationSchedule day(testing::DefaultHouse().id, n, kT0, kSlot);
  const int only = day.OpeningOrder()[0];   // open at the first slot
  const int other = day.OpeningOrder()[1];  // closed by the schedule at the first slot
  // Every other room above the guard's upper bound: the guard closes them, and one circuit
  // cannot take the heat pump's minimum output, so it must not run for it alone.
  std::vector<double> rooms_c(n, 21.8);  // above reference + 0.75 K, half the warm side
  rooms_c[only] = 21.0;
  ControlLoopState state = loop->InitialState(kT0);
  auto alone = loop->Step(Inputs(kT0, rooms_c, kT0), &state);
  ASSERT_TRUE(alone.ok());
  ASSERT_EQ(alone->setpoints.source, SetpointSource::kExcitation);
  EXPECT_FALSE(alone->setpoints.heat_pump_on);
  // Unless that room is cold: comfort before the minimum output.
  rooms_c[only] = 20.4;
  ControlLoopState cold = loop->InitialState(kT0);
  auto heated = loop->Step(Inputs(kT0, rooms_c, kT0), &cold);
  ASSERT_TRUE(heated.ok());
  EXPECT_TRUE(heated->setpoints.heat_pump_on);
  EXPECT_TRUE(heated->setpoints.valves_open[only]);
  rooms_c[only] = 21.0;
  // With rooms the schedule has closed inside the band, below the guard's upper bound,
  // they are opened too, coldest first, and the heat pump runs.
  const std::vector<bool> scheduled = day.ValvesOpen(kT0);
  for (int r = 0; r < n; ++r) {
    if (!scheduled[r]) rooms_c[r] = 21.3;
  }
  rooms_c[other] = 20.9;
  ControlLoopState fresh = loop->InitialState(kT0);
  auto topped = loop->Step(Inputs(kT0, rooms_c, kT0), &fresh);
  ASSERT_TRUE(topped.ok());
  ASSERT_EQ(topped->setpoints.source, SetpointSource::kExcitation);
  EXPECT_TRUE(topped->setpoints.heat_pump_on);
  EXPECT_TRUE(topped->setpoints.valves_open[only]);
  EXPECT_TRUE(topped->setpoints.valves_open[other]) << "the coldest room is opened first";
}

TEST(ExcitationControl, StaleDataGiveFrostSafeHeatingEvenDuringTheDay) {
  auto loop = MakeLoop();
  ControlLoopState state = loop->InitialState(kT0);
  const std::vector<double> rooms_c(Rooms(), 21.0);
  ASSERT_TRUE(loop->Step(Inputs(kT0, rooms_c, kT0), &state).ok());
  ControlStepInputs late = Inputs(kT0 + 2 * 3600, rooms_c, kT0);
  late.measurement.time_s = kT0;  // the newest sample is two hours old
  auto r = loop->Step(late, &state);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->setpoints.stale);
  EXPECT_EQ(r->setpoints.source, SetpointSource::kFallback);
}

TEST(ExcitationControl, AStateStoredDuringTheDayDecodes) {
  auto loop = MakeLoop();
  ControlLoopState state = loop->InitialState(kT0);
  ASSERT_TRUE(loop->Step(Inputs(kT0, std::vector<double>(Rooms(), 21.0), kT0), &state).ok());
  auto decoded = DecodeControlLoopState(EncodeControlLoopState(state));
  ASSERT_TRUE(decoded.ok()) << decoded.status().message();
  EXPECT_EQ(decoded->last_setpoints.source, SetpointSource::kExcitation);
}

}  // namespace
}  // namespace heatmpc
