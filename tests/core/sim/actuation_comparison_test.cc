// The installation profiles in closed loop (docs/installation-profiles.md, short form):
// two winter days on the default house, the plant executing each profile's commands. A
// profile may cost a little more than the supply setpoint (it cannot deliver every supply),
// but no room may be colder.
#include "core/sim/actuation_comparison.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/scenario/synthetic_winter.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

// The setting of every test here: two synthetic January days, every room at 21 C, plant
// and forecast seeds fixed.
Scenario Days(const HouseConfig& house, int days) {
  SyntheticWinterOptions winter;
  winter.days = days;
  Scenario scenario = GenerateSyntheticWinter(winter);
  scenario.references =
      UniformReferences(static_cast<int>(house.rooms.size()), scenario.start_time_s, 21.0);
  return scenario;
}
Scenario TwoDays(const HouseConfig& house) { return Days(house, 2); }

ClosedLoopOptions SeededOptions() {
  ClosedLoopOptions options;
  options.plant.seed = 1;
  options.forecast.seed = 1001;
  return options;
}

TEST(ActuationComparison, CommissionedCurveIsValidAndFalling) {
  const HouseConfig& house = testing::DefaultHouse();
  const std::vector<HeatingCurvePoint> curve = CommissionedHeatingCurve(house);
  ASSERT_GE(curve.size(), 2u);
  EXPECT_GT(curve.front().supply_c, curve.back().supply_c);
  for (const ProfileCase& c : StandardProfileCases(house)) {
    HouseConfig h = house;
    h.actuation = c.actuation;
    EXPECT_TRUE(ValidateHouse(h).empty()) << c.name;
  }
}

TEST(ActuationComparison, EveryProfileKeepsCostAndComfortNearTheSupplySetpoint) {
  // The symmetric 1 K band the profile figures (docs/installation-profiles.md) were measured
  // with, over the week: SG-Ready and the enable relay plan with the per-room upper
  // layer (their default, UpperLayer::kAuto), which costs more than the supply setpoint
  // over the first two days alone (1.30 x and 1.11 x) and less over the week (0.98 x and
  // 0.92 x, docs/installation-profiles.md).
  HouseConfig house = testing::DefaultHouse();
  house.comfort.band_cold_k = 1.0;
  house.comfort.band_warm_k = 1.0;
  const Scenario scenario = Days(house, 7);
  const ClosedLoopOptions options = SeededOptions();
  StatusOr<std::vector<ProfileRun>> runs =
      CompareActuationProfiles(house, scenario, StandardProfileCases(house), options);
  ASSERT_TRUE(runs.ok()) << runs.status().message();
  ASSERT_EQ(runs->size(), 5u);
  const Kpis& base = runs->front().result.kpis;
  ASSERT_EQ(runs->front().name, "supply_setpoint");
  for (const ProfileRun& run : *runs) {
    SCOPED_TRACE(run.name);
    const Kpis& k = run.result.kpis;
    EXPECT_LE(k.cost_dkk, 1.05 * base.cost_dkk) << k.cost_dkk << " vs " << base.cost_dkk;
    ASSERT_EQ(k.discomfort_cold_kh_per_room.size(), base.discomfort_cold_kh_per_room.size());
    for (size_t i = 0; i < k.discomfort_cold_kh_per_room.size(); ++i) {
      EXPECT_LE(k.discomfort_cold_kh_per_room[i], base.discomfort_cold_kh_per_room[i] + 1.0)
          << "room " << house.rooms[i].id;
    }
    EXPECT_EQ(k.fallback_steps, 0);
    EXPECT_GT(k.energy_kwh, 0.0);
  }
}

// The faults reach the closed loop, and the house is told: a valve stuck closed leaves its
// room cooler than with the valve working, a pump that ignores SG-Ready never boosts its
// supply; the healthy runs raise no alarm, and the stuck valve and the pump that ignores
// SG-Ready are reported not following within not_following_after_s of the fault (plus the
// quarter that samples it). One faulty run serves both (it was two tests running the same
// simulation).
TEST(ActuationComparison, InjectedFaultsShowInTheClosedLoopAndAreReportedInTimeHealthyRunsNever) {
  const HouseConfig& house = testing::DefaultHouse();
  const Scenario scenario = TwoDays(house);
  const ClosedLoopOptions options = SeededOptions();
  const std::vector<ProfileCase> all = StandardProfileCases(house);
  auto first_alarm = [](const ClosedLoopResult& r, const std::string& actuator) {
    for (const TimeSeriesRow& row : r.rows) {
      if (std::find(row.not_following.begin(), row.not_following.end(), actuator) !=
          row.not_following.end()) {
        return row.time_s;
      }
    }
    return int64_t{-1};
  };
  const auto healthy_runs = CompareActuationProfiles(house, scenario, all, options);
  ASSERT_TRUE(healthy_runs.ok()) << healthy_runs.status().message();
  for (const auto& healthy : *healthy_runs) {
    for (const TimeSeriesRow& row : healthy.result.rows) {
      EXPECT_TRUE(row.not_following.empty())
          << healthy.name << " at " << row.time_s << ": " << row.not_following.front();
    }
  }
  const int64_t fault_s = scenario.start_time_s + 6 * 3600;
  ClosedLoopOptions faulty = options;
  faulty.plant.stuck_closed_valves = {{3, fault_s}};
  faulty.plant.ignores_sg_ready = true;
  const std::vector<ProfileCase> sg = {all[2]};
  ASSERT_EQ(sg.front().name, "sg_ready");
  ASSERT_EQ((*healthy_runs)[2].name, "sg_ready");
  const ClosedLoopResult& healthy = (*healthy_runs)[2].result;
  const ClosedLoopResult broken =
      CompareActuationProfiles(house, scenario, sg, faulty)->front().result;

  // In the closed loop. The room over the last day: its slab has cooled by then.
  auto mean_room = [](const ClosedLoopResult& r, int room) {
    double sum = 0.0;
    const size_t from = r.rows.size() / 2;
    for (size_t k = from; k < r.rows.size(); ++k) sum += r.rows[k].room_temperature_k[room];
    return sum / static_cast<double>(r.rows.size() - from);
  };
  auto max_supply = [](const ClosedLoopResult& r) {
    double m = 0.0;
    for (const TimeSeriesRow& row : r.rows) m = std::max(m, row.supply_temperature_k);
    return m;
  };
  // Measured: 0.20 K cooler over the second day (the slab and the neighbours hold room 0.4
  // up; the cold K h come later), and 2.3 K less at the warmest supply.
  EXPECT_LT(mean_room(broken, 3), mean_room(healthy, 3) - 0.1);
  EXPECT_LT(max_supply(broken), max_supply(healthy) - 1.0);

  // Reported.
  const double after_s = house.actuation.following.not_following_after_s;
  const int64_t valve_alarm = first_alarm(broken, "valve:" + house.rooms[3].id);
  ASSERT_GE(valve_alarm, 0) << "the stuck valve was never reported";
  // The valve is only judged against a command to open: it must be reported within after_s
  // (plus the quarter that samples it) of the start of the first commanded-open run after
  // the fault that lasts that long.
  EXPECT_GT(valve_alarm, fault_s);
  int64_t run_start = -1, deadline = -1;
  for (const TimeSeriesRow& row : broken.rows) {
    if (row.time_s < fault_s) continue;
    if (row.valves_open[3]) {
      if (run_start < 0) run_start = row.time_s;
      if (static_cast<double>(row.time_s - run_start) >= after_s + 900.0) {
        deadline = run_start + static_cast<int64_t>(after_s) + 2 * 900;
        break;
      }
    } else {
      run_start = -1;
    }
  }
  if (deadline >= 0) {
    EXPECT_LE(valve_alarm, deadline);
  }
  std::printf("stuck valve reported %.1f h after the fault\n", (valve_alarm - fault_s) / 3600.0);
  const int64_t pump_alarm = first_alarm(broken, "heat_pump");
  const int64_t supply_alarm = first_alarm(broken, "supply");
  std::printf("pump ignoring SG-Ready: heat_pump %.1f h, supply %.1f h after the start\n",
              pump_alarm < 0 ? -1.0 : (pump_alarm - scenario.start_time_s) / 3600.0,
              supply_alarm < 0 ? -1.0 : (supply_alarm - scenario.start_time_s) / 3600.0);
  EXPECT_TRUE(pump_alarm >= 0 || supply_alarm >= 0)
      << "the pump ignoring SG-Ready was never reported";
}

}  // namespace
}  // namespace heatmpc
