// The grid operator's limits as the controller takes them: house-file windows in Danish
// local time expanded to absolute intervals, merged with pushed ones, per-step flags,
// validation of pushed intervals (max_locks_per_day), and the cap on the supply.
#include "core/control/grid_limits.h"

#include <gtest/gtest.h>

#include <limits>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/model/heat_pump_model.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

constexpr int64_t kMonday = 1609718400;        // 2021-01-04T00:00:00Z, a Monday (CET, UTC+1)
constexpr int64_t kSummerMonday = 1625443200;  // 2021-07-05T00:00:00Z, a Monday (CEST, UTC+2)
constexpr double kInf = std::numeric_limits<double>::infinity();

GridLimitWindowConfig Lock(int start_minute, int end_minute, std::vector<int> weekdays = {}) {
  GridLimitWindowConfig w;
  w.weekdays = std::move(weekdays);
  w.start_minute = start_minute;
  w.end_minute = end_minute;
  w.lock = true;
  return w;
}

GridLimitWindowConfig Cap(int start_minute, int end_minute, double cap_w) {
  GridLimitWindowConfig w;
  w.start_minute = start_minute;
  w.end_minute = end_minute;
  w.electric_power_max_w = cap_w;
  return w;
}

TEST(GridLimits, WindowsAreDanishLocalTimeOnTheirWeekdays) {
  GridLimitsConfig config;
  config.windows = {Lock(17 * 60, 19 * 60, {0, 1, 2, 3, 4})};  // weekdays 17:00-19:00
  // Monday to Sunday in winter: five locks, 16:00Z-18:00Z.
  std::vector<GridLimitInterval> week =
      ExpandGridLimitWindows(config, kMonday, kMonday + 7 * 86400);
  ASSERT_EQ(week.size(), 5u);
  for (int d = 0; d < 5; ++d) {
    EXPECT_EQ(week[d].from_s, kMonday + d * 86400 + 16 * 3600);
    EXPECT_EQ(week[d].to_s, kMonday + d * 86400 + 18 * 3600);
    EXPECT_TRUE(week[d].lock);
  }
  // Summer: CEST, 15:00Z-17:00Z.
  std::vector<GridLimitInterval> summer =
      ExpandGridLimitWindows(config, kSummerMonday, kSummerMonday + 86400);
  ASSERT_EQ(summer.size(), 1u);
  EXPECT_EQ(summer[0].from_s, kSummerMonday + 15 * 3600);
  EXPECT_EQ(DanishClockTime(summer[0].to_s), "19:00");
  EXPECT_EQ(DanishClockTime(week[0].to_s), "19:00");
}

TEST(GridLimits, AWindowPastMidnightBelongsToTheDayItStarts) {
  GridLimitsConfig config;
  config.windows = {Cap(22 * 60, 6 * 60, 4200.0)};
  // Asking from Tuesday 03:00 local finds Monday's window, which runs into Tuesday.
  const int64_t tuesday_3_local = kMonday + 86400 + 2 * 3600;
  std::vector<GridLimitInterval> g =
      ExpandGridLimitWindows(config, tuesday_3_local, tuesday_3_local + 3600);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].from_s, kMonday + 21 * 3600);       // Monday 22:00 local
  EXPECT_EQ(g[0].to_s, kMonday + 86400 + 5 * 3600);  // Tuesday 06:00 local
  EXPECT_FALSE(g[0].lock);
  EXPECT_EQ(g[0].electric_power_max_w, 4200.0);
}

TEST(GridLimits, WindowEdgesInTheDaylightSavingHours) {
  GridLimitsConfig config;
  config.windows = {Lock(2 * 60 + 30, 4 * 60)};  // 02:30-04:00 local
  // 2021-03-28: 02:00-03:00 local does not exist; the lock starts at the change, 01:00Z.
  const int64_t spring = UnixSecondsFromUtc({2021, 3, 28, 0, 0, 0});
  std::vector<GridLimitInterval> g = ExpandGridLimitWindows(config, spring, spring + 86400);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].from_s, spring + 3600);
  EXPECT_EQ(g[0].to_s, spring + 2 * 3600);  // 04:00 CEST
  // 2021-10-31: 02:00-03:00 local happens twice; the lock starts at the first, 00:30Z.
  const int64_t autumn = UnixSecondsFromUtc({2021, 10, 31, 0, 0, 0});
  g = ExpandGridLimitWindows(config, autumn, autumn + 86400);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].from_s, autumn + 1800);
  EXPECT_EQ(g[0].to_s, autumn + 3 * 3600);  // 04:00 CET
}

TEST(GridLimits, StepsAreLockedByAnyOverlapAndCappedByTheSmallestCap) {
  const std::vector<GridLimitInterval> limits = {
      {kMonday + 3600 + 1800, kMonday + 2 * 3600 + 900, true, 0.0},  // 01:30-02:15Z
      {kMonday, kMonday + 5 * 3600, false, 1200.0},
      {kMonday + 4 * 3600, kMonday + 6 * 3600, false, 800.0},
  };
  const GridLimitSteps s = GridLimitsForSteps(limits, kMonday, 3600, 7);
  EXPECT_EQ(s.locked, (std::vector<bool>{false, true, true, false, false, false, false}));
  EXPECT_EQ(s.electric_power_max_w,
            (std::vector<double>{1200.0, 1200.0, 1200.0, 1200.0, 800.0, 800.0, kInf}));
  EXPECT_TRUE(s.any());
  EXPECT_FALSE(GridLimitsForSteps({}, kMonday, 3600, 3).any());
  // The lock overlapping a quarter-hour, followed through a touching one.
  std::vector<GridLimitInterval> chained = limits;
  chained.push_back({kMonday + 2 * 3600 + 900, kMonday + 3 * 3600, true, 0.0});
  EXPECT_EQ(LockOverlapping(chained, kMonday + 3600 + 1800, kMonday + 3600 + 2700),
            kMonday + 3 * 3600);
  EXPECT_FALSE(LockOverlapping(chained, kMonday + 3600, kMonday + 3600 + 1800).has_value())
      << "[01:00, 01:30) ends where the lock starts";
  EXPECT_EQ(ElectricCapOverlapping(limits, kMonday + 4 * 3600, kMonday + 4 * 3600 + 900)
                .electric_power_max_w,
            800.0);
}

TEST(GridLimits, MergesTheHouseFilesWindowsWithPushedIntervals) {
  GridLimitsConfig config;
  config.windows = {Lock(17 * 60, 19 * 60)};
  const std::vector<GridLimitInterval> pushed = {
      {kMonday + 8 * 3600, kMonday + 9 * 3600, true, 0.0},
      {kMonday + 5 * 86400, kMonday + 5 * 86400 + 3600, true, 0.0},  // outside the range
  };
  const std::vector<GridLimitInterval> merged =
      MergeGridLimits(config, pushed, kMonday, kMonday + 86400);
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(merged[0].from_s, kMonday + 8 * 3600);
  EXPECT_EQ(merged[1].from_s, kMonday + 16 * 3600);
}

TEST(GridLimits, PushedIntervalsAreValidatedWithTheirField) {
  GridLimitsConfig config;
  config.windows = {Lock(17 * 60, 19 * 60), Lock(7 * 60, 8 * 60)};  // two a day
  config.max_locks_per_day = 3;
  const int64_t d = kMonday;
  std::vector<GridLimitInterval> pushed = {
      {d + 10 * 3600, d + 10 * 3600, true, 0.0},              // empty
      {d + 11 * 3600, d + 12 * 3600, false, 0.0},             // a cap of 0 W
      {d + 11 * 3600, d + 12 * 3600, false, std::nan("")},    // not a number
      {d + 12 * 3600, d + 12 * 3600 + 2 * 86400, true, 0.0},  // a two-day lock
  };
  FieldProblems p = ValidateGridLimitIntervals(pushed, config, "/grid_limits");
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0].path, "/grid_limits/0/to_s");
  EXPECT_EQ(p[1].path, "/grid_limits/1/electric_power_max_w");
  EXPECT_EQ(p[2].path, "/grid_limits/2/electric_power_max_w");
  EXPECT_EQ(p[3].path, "/grid_limits/3/to_s");
  // A third lock on Monday fits, a fourth does not; one touching another counts once.
  pushed = {{d + 10 * 3600, d + 11 * 3600, true, 0.0},
            {d + 11 * 3600, d + 12 * 3600, true, 0.0},  // continues the one before
            {d + 13 * 3600, d + 14 * 3600, false, 4200.0},
            {d + 20 * 3600, d + 21 * 3600, true, 0.0}};
  p = ValidateGridLimitIntervals(pushed, config, "");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].path, "/3");
  EXPECT_NE(p[0].message.find("max_locks_per_day = 3"), std::string::npos) << p[0].message;
  EXPECT_TRUE(ValidateGridLimitIntervals({pushed[0], pushed[1], pushed[2]}, config, "").empty());
  // On Tuesday there is room again.
  EXPECT_TRUE(
      ValidateGridLimitIntervals({{d + 86400 + 3600, d + 86400 + 7200, true, 0.0}}, config, "")
          .empty());
}

TEST(GridLimits, TheSupplyUnderACapIsTheHighestWhoseElectricPowerFits) {
  const HeatPumpConfig hp = testing::DefaultHouse().heat_pump;
  const HeatPumpModel pump(hp);
  const double ambient_k = KelvinFromCelsius(-5.0), floor_k = KelvinFromCelsius(24.0);
  const double k_w_per_k = 400.0;  // open circuits: heat = k (T_s - T_f)
  auto heat_w = [&](double supply_k) { return k_w_per_k * (supply_k - floor_k); };
  auto electric_w = [&](double supply_k) {
    const double cop = *HeatPumpModel::CarnotCop(supply_k, ambient_k);
    return *pump.ElectricPowerForHeatW(heat_w(supply_k), cop);
  };
  const double requested_k = KelvinFromCelsius(33.0);
  ASSERT_GT(electric_w(requested_k), 900.0);
  const CappedSupply c = LimitSupplyToElectricCap(hp, 900.0, requested_k, 0.0, ambient_k, heat_w);
  EXPECT_FALSE(c.off);
  EXPECT_TRUE(c.lowered);
  EXPECT_LT(c.supply_temperature_k, requested_k);
  EXPECT_LE(electric_w(c.supply_temperature_k), 900.0 + 1e-6);
  EXPECT_GT(electric_w(c.supply_temperature_k + 0.01), 900.0) << "the highest that fits";
  // A cap above what is needed changes nothing; one below the minimum switches off.
  const CappedSupply loose =
      LimitSupplyToElectricCap(hp, 1400.0, requested_k, 0.0, ambient_k, heat_w);
  EXPECT_FALSE(loose.lowered);
  EXPECT_EQ(loose.supply_temperature_k, requested_k);
  EXPECT_TRUE(LimitSupplyToElectricCap(hp, hp.electric_power_min_w - 1.0, requested_k, 0.0,
                                       ambient_k, heat_w)
                  .off);
  // Not below a given lowest supply: then it does not fit.
  const CappedSupply floored =
      LimitSupplyToElectricCap(hp, 900.0, requested_k, requested_k - 0.5, ambient_k, heat_w);
  EXPECT_FALSE(floored.fits);
  EXPECT_EQ(floored.supply_temperature_k, requested_k - 0.5);
}

TEST(GridLimits, ALockedSlotIsOffWhateverProducedTheSetpoint) {
  const HouseConfig& house = testing::DefaultHouse();
  Setpoints s;
  s.heat_pump_on = true;
  s.valves_open.assign(house.rooms.size(), true);
  s.supply_temperature_k = KelvinFromCelsius(30.0);
  s.source = SetpointSource::kExcitation;
  const std::vector<GridLimitInterval> limits = {
      {kMonday + 16 * 3600, kMonday + 18 * 3600, true, 0.0}};
  GridCapContext cap;
  cap.heat_w = [](const std::vector<bool>&, double) { return 3000.0; };
  Setpoints before = s;
  EXPECT_EQ(ApplyGridLimits(house, limits, kMonday + 15 * 3600, kMonday + 15 * 3600 + 900, cap, &s),
            "");
  EXPECT_TRUE(s.heat_pump_on) << "before the lock";
  const std::string note =
      ApplyGridLimits(house, limits, kMonday + 17 * 3600 + 2700, kMonday + 18 * 3600, cap, &s);
  EXPECT_EQ(note, "grid lock until 19:00: heat pump off");
  EXPECT_FALSE(s.heat_pump_on);
  EXPECT_EQ(std::count(s.valves_open.begin(), s.valves_open.end(), true), 0);
  EXPECT_EQ(s.reason, "grid lock until 19:00");
  EXPECT_EQ(s.source, before.source) << "the path that produced it stays named";
}

TEST(GridLimits, UnderACapTheWarmestValveClosesBeforeTheSupplyDropsBelowTheRunningCompressors) {
  const HouseConfig& house = testing::DefaultHouse();
  Setpoints s;
  s.heat_pump_on = true;
  s.valves_open.assign(house.rooms.size(), false);
  s.valves_open[0] = s.valves_open[1] = true;
  s.supply_temperature_k = KelvinFromCelsius(33.0);
  GridCapContext cap;
  cap.ambient_k = KelvinFromCelsius(-5.0);
  cap.heat_w = [](const std::vector<bool>& open, double supply_k) {
    return 200.0 * ((open[0] ? 1 : 0) + (open[1] ? 1 : 0)) * (supply_k - KelvinFromCelsius(24.0));
  };
  cap.lowest_supply_k = KelvinFromCelsius(32.5);  // the compressor runs at 34 C
  cap.closable_rooms = {1, 0};                    // room 1 is the warmest
  const std::vector<GridLimitInterval> limits = {{kMonday, kMonday + 3600, false, 900.0}};
  const std::string note = ApplyGridLimits(house, limits, kMonday, kMonday + 900, cap, &s);
  EXPECT_TRUE(s.heat_pump_on);
  EXPECT_TRUE(s.valves_open[0]);
  EXPECT_FALSE(s.valves_open[1]);
  EXPECT_EQ(s.supply_temperature_k, KelvinFromCelsius(33.0)) << "one circuit takes 1.8 kW at 33 C";
  EXPECT_NE(note.find("grid cap 900 W until 02:00: supply 33.0 C, 1 valve(s) closed"),
            std::string::npos)
      << note;
  // No valve to close: the cap wins over the supply rule.
  s.valves_open[1] = true;
  cap.closable_rooms.clear();
  ApplyGridLimits(house, limits, kMonday, kMonday + 900, cap, &s);
  EXPECT_LT(s.supply_temperature_k, KelvinFromCelsius(32.5));
}

}  // namespace
}  // namespace heatmpc
