// Issue 24, item 2: grid limits in closed loop. The house file has a daily 2 h lock at the
// evening peak and a nightly cap; the plant twin (not the model) enforces the lock on its
// side whatever it is told and counts the compressor minutes the lock blocked. The MPC
// hierarchy plans around both: no compressor minute in a lock window, the cap respected,
// the rooms in their band. The thermostat, which knows nothing of the grid, is blocked.
#include <gtest/gtest.h>

#include <cmath>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/control/grid_limits.h"
#include "core/scenario/synthetic_winter.h"
#include "core/sim/actuation_comparison.h"
#include "core/sim/closed_loop.h"
#include "core/sim/controller_factory.h"
#include "core/sim/plant.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

const int64_t kMonday = UnixSecondsFromUtc({2021, 1, 4, 0, 0, 0});
constexpr int kDays = 4;
constexpr double kCapW = 900.0;

HouseConfig HouseWithGridLimits() {
  HouseConfig house = testing::DefaultHouse();
  GridLimitWindowConfig lock;
  lock.start_minute = 17 * 60;  // 17:00-19:00 Danish time, every day
  lock.end_minute = 19 * 60;
  lock.lock = true;
  GridLimitWindowConfig cap;
  cap.start_minute = 23 * 60;  // 23:00-05:00, past midnight
  cap.end_minute = 5 * 60;
  cap.electric_power_max_w = kCapW;
  house.grid_limits.windows = {lock, cap};
  return house;
}

ClosedLoopResult RunWinter(const HouseConfig& house, const std::string& controller_name,
                           uint64_t seed) {
  SyntheticWinterOptions o;
  o.start_time_s = kMonday;
  o.days = kDays;
  o.mean_temperature_c = -2.0;  // a cold spell: the lock costs comfort if not planned for
  Scenario s = GenerateSyntheticWinter(o);
  s.references = UniformReferences(static_cast<int>(house.rooms.size()), s.start_time_s, 21.0);
  std::unique_ptr<Controller> controller = MakeController(controller_name, house).value();
  ClosedLoopOptions options;
  options.plant.seed = seed;
  options.forecast.seed = seed + 100;
  StatusOr<ClosedLoopResult> r = RunClosedLoop(house, s, *controller, options);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.ok() ? std::move(r).value() : ClosedLoopResult{};
}

TEST(ClosedLoopGridLimits, TheMpcRunsNoCompressorMinuteInALockAndKeepsTheRoomsInBand) {
  // About 6 s: three 4-day runs on each of two plants.
  for (uint64_t seed : {5, 8}) {
    SCOPED_TRACE("plant seed " + std::to_string(seed));
    const HouseConfig house = HouseWithGridLimits();
    const ClosedLoopResult mpc = RunWinter(house, "mpc", seed);
    const std::vector<GridLimitInterval> limits =
        ExpandGridLimitWindows(house.grid_limits, kMonday, kMonday + kDays * 86400);
    ASSERT_EQ(limits.size(), 2u * kDays + 1) << "a lock and a cap a day, and Sunday night's cap";
    EXPECT_EQ(mpc.kpis.compressor_minutes_in_locks, 0.0);
    EXPECT_EQ(mpc.kpis.fallback_steps, 0);
    int locked_rows = 0, capped_rows = 0;
    for (const TimeSeriesRow& row : mpc.rows) {
      const int64_t end_s = row.time_s + 900;
      if (LockOverlapping(limits, row.time_s, end_s)) {
        ++locked_rows;
        EXPECT_EQ(row.compressor_on_fraction, 0.0) << FormatTime(row.time_s);
        EXPECT_FALSE(row.heat_pump_on) << FormatTime(row.time_s);
        EXPECT_TRUE(row.grid_locked);
      }
      if (ElectricCapOverlapping(limits, row.time_s, end_s).electric_power_max_w < 1e9) {
        ++capped_rows;
        EXPECT_LE(row.electric_w, kCapW + 1e-6) << FormatTime(row.time_s);
      }
    }
    EXPECT_EQ(locked_rows, kDays * 8);
    EXPECT_GT(capped_rows, kDays * 20);
    // In band: no room is cold, and the limits cost no more than 1 K h of discomfort
    // against the same run without them (room 0.1 runs warm on its sun and gains either way).
    const ClosedLoopResult free = RunWinter(testing::DefaultHouse(), "mpc", seed);
    for (size_t i = 0; i < mpc.kpis.discomfort_cold_kh_per_room.size(); ++i) {
      EXPECT_LT(mpc.kpis.discomfort_cold_kh_per_room[i], 0.25) << "room " << house.rooms[i].id;
    }
    EXPECT_LT(mpc.kpis.discomfort_kh, free.kpis.discomfort_kh + 1.0);
    EXPECT_LE(mpc.kpis.low_load_stops, free.kpis.low_load_stops + 1);
    std::printf(
        "[ grid ] mpc: discomfort %.2f K h (cold %.2f; %.2f without the limits), "
        "compressor minutes in locks %.0f, dimmed %.0f of %d capped minutes, cost %.2f DKK "
        "(%.2f without), starts %lld\n",
        mpc.kpis.discomfort_kh, mpc.kpis.discomfort_cold_kh, free.kpis.discomfort_kh,
        mpc.kpis.compressor_minutes_in_locks, mpc.kpis.dimmed_minutes, capped_rows * 15,
        mpc.kpis.cost_dkk, free.kpis.cost_dkk, static_cast<long long>(mpc.kpis.compressor_starts));

    // The thermostat knows nothing of the grid: the plant blocks its compressor in the locks.
    const ClosedLoopResult rbc = RunWinter(house, "rbc", seed);
    EXPECT_GT(rbc.kpis.compressor_minutes_in_locks, 60.0);
    // The MPC holds its setpoints under the cap on its model, so the plant has to hold its
    // compressor at the cap less often than the thermostat's. Not never: the plant is not the
    // model (its flows, floor coupling and two-layer slab differ), so a setpoint at the cap on
    // the model may ask the plant for a little more, and the plant dims it, as the grid
    // operator's box would (docs/flex-mpc.md, "Grid limits").
    EXPECT_LT(mpc.kpis.dimmed_minutes, rbc.kpis.dimmed_minutes);
    std::printf(
        "[ grid ] rbc: discomfort %.2f K h (worst room %.2f), compressor minutes in locks "
        "%.0f, dimmed %.0f min\n",
        rbc.kpis.discomfort_kh, rbc.kpis.discomfort_kh_worst_room,
        rbc.kpis.compressor_minutes_in_locks, rbc.kpis.dimmed_minutes);
  }
}

// The plant side alone: told to heat at full supply through a lock, the compressor stays
// off and rests its minimum off-time from the stop; under a cap it is dimmed.
TEST(PlantGridLimits, ALockKeepsTheCompressorOffAndACapDimsIt) {
  const HouseConfig& house = testing::DefaultHouse();
  const int n = static_cast<int>(house.rooms.size());
  StatusOr<Plant> plant = Plant::Create(house, PlantOptions{}, kMonday, 1);
  ASSERT_TRUE(plant.ok()) << plant.status().message();
  plant->InitialiseSteadyState(std::vector<double>(n, KelvinFromCelsius(20.0)),
                               KelvinFromCelsius(-5.0));
  const int64_t lock_from = kMonday + 1800, lock_to = kMonday + 3600;
  const int64_t cap_from = kMonday + 5 * 3600;
  plant->SetGridLimits(
      {{lock_from, lock_to, true, 0.0}, {cap_from, cap_from + 3600, false, 600.0}});
  Setpoints heat;
  heat.heat_pump_on = true;
  heat.valves_open.assign(n, true);
  heat.supply_temperature_k = KelvinFromCelsius(35.0);
  const PlantEnvironment env{KelvinFromCelsius(-5.0), 0.0, std::nullopt};
  int blocked_s = 0;
  int64_t first_run_after_lock = -1;
  for (int64_t t = kMonday; t < cap_from + 3600; t += 60) {
    const PlantStepResult r = plant->Step(heat, env);
    if (t < lock_from) {
      EXPECT_TRUE(r.compressor_on) << FormatTime(t);
    }
    if (t >= lock_from && t < lock_to) {
      EXPECT_FALSE(r.compressor_on) << FormatTime(t);
      EXPECT_TRUE(r.grid_locked);
      blocked_s += r.compressor_blocked_by_lock ? 60 : 0;
    }
    if (t >= lock_to && first_run_after_lock < 0 && r.compressor_on) first_run_after_lock = t;
    if (t >= cap_from) {
      EXPECT_LE(r.electric_w, 600.0 + 1e-9) << FormatTime(t);
      if (t >= cap_from + 1200) {
        EXPECT_TRUE(r.dimmed_by_cap) << FormatTime(t);
      }
    }
  }
  EXPECT_EQ(blocked_s, 1800);
  EXPECT_EQ(first_run_after_lock, lock_from + static_cast<int64_t>(house.heat_pump.min_off_time_s))
      << "the compressor the lock stopped rests its minimum off-time";
}

// The same limits with an SG-Ready pump and with an enable relay, which plan per room
// (flex_mpc.upper_layer "auto"): the per-room plan takes the locks and the cap as exact
// constraints too. One plant, about 30 s.
TEST(ClosedLoopGridLimits, ThePerRoomPlanOfTheOnOffProfilesRunsNoCompressorMinuteInALock) {
  for (HeatPumpActuation pump : {HeatPumpActuation::kSgReady, HeatPumpActuation::kEnableRelay}) {
    SCOPED_TRACE(HeatPumpActuationName(pump));
    HouseConfig house = HouseWithGridLimits();
    house.actuation = CommissionedActuation(house, pump, ValveActuation::kRelays);
    ASSERT_EQ(ResolvedUpperLayer(house), UpperLayer::kPerRoom);
    const ClosedLoopResult mpc = RunWinter(house, "mpc", 5);
    EXPECT_EQ(mpc.kpis.compressor_minutes_in_locks, 0.0);
    EXPECT_EQ(mpc.kpis.fallback_steps, 0);
    const std::vector<GridLimitInterval> limits =
        ExpandGridLimitWindows(house.grid_limits, kMonday, kMonday + kDays * 86400);
    int locked_rows = 0;
    for (const TimeSeriesRow& row : mpc.rows) {
      if (LockOverlapping(limits, row.time_s, row.time_s + 900)) {
        ++locked_rows;
        EXPECT_EQ(row.compressor_on_fraction, 0.0) << FormatTime(row.time_s);
      }
    }
    EXPECT_EQ(locked_rows, kDays * 8);
    for (size_t i = 0; i < mpc.kpis.discomfort_cold_kh_per_room.size(); ++i) {
      EXPECT_LT(mpc.kpis.discomfort_cold_kh_per_room[i], 0.25) << "room " << house.rooms[i].id;
    }
    std::printf(
        "[ grid ] %s per room: discomfort %.2f K h (cold %.2f), cost %.2f DKK, "
        "dimmed %.0f min\n",
        HeatPumpActuationName(pump), mpc.kpis.discomfort_kh, mpc.kpis.discomfort_cold_kh,
        mpc.kpis.cost_dkk, mpc.kpis.dimmed_minutes);
  }
}

}  // namespace
}  // namespace heatmpc
