// Issue 16, item 11: a scenario's references from a weekly schedule; every controller and
// the KPIs see the reference in force, and only a controller that looks ahead is told the
// coming ones.
#include <gtest/gtest.h>

#include <map>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/scenario/synthetic_winter.h"
#include "core/sim/closed_loop.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

double K(double c) { return KelvinFromCelsius(c); }
// Monday 2021-01-04 00:00 UTC (01:00 in Copenhagen).
const int64_t kMonday = UnixSecondsFromUtc({2021, 1, 4, 0, 0, 0});

ReferenceSchedule Setback(int rooms) {
  ReferenceSchedule s;
  s.rooms.assign(rooms, {{kEveryWeekday, 6 * 60, K(21)}, {kEveryWeekday, 22 * 60, K(18)}});
  return s;
}

Scenario OneDay(int rooms) {
  SyntheticWinterOptions o;
  o.start_time_s = kMonday;
  o.days = 1;
  Scenario s = GenerateSyntheticWinter(o);
  s.name = "test";
  s.references = UniformReferences(rooms, kMonday, 20.0, kMonday + 17 * 3600, 23.0);
  return s;
}

TEST(ApplySchedule, TheScheduleGovernsAndALaterChangeHoldsUntilTheNextSwitch) {
  const int n = 2;
  Scenario s = OneDay(n);
  ASSERT_TRUE(ApplySchedule(Setback(n), n, &s).ok());
  EXPECT_TRUE(s.references_scheduled);
  EXPECT_EQ(ReferencesAt(s, kMonday)[0], K(18));                  // 01:00 local: night
  EXPECT_EQ(ReferencesAt(s, kMonday + 5 * 3600 - 60)[0], K(18));  // 05:59
  EXPECT_EQ(ReferencesAt(s, kMonday + 5 * 3600)[0], K(21));       // 06:00
  EXPECT_EQ(ReferencesAt(s, kMonday + 17 * 3600)[1], K(23));      // 18:00: changed by hand
  EXPECT_EQ(ReferencesAt(s, kMonday + 21 * 3600)[1], K(18));      // 22:00: the setback
  ReferenceSchedule bad = Setback(n);
  bad.rooms[0][0].minute_of_day = 1440;
  EXPECT_FALSE(ApplySchedule(bad, n, &s).ok());
}

// Records what the closed loop hands it; keeps the heat pump off.
class RecordingController : public Controller {
 public:
  explicit RecordingController(int look_ahead) : look_ahead_(look_ahead) {}
  std::string name() const override { return "recording"; }
  double period_s() const override { return 900.0; }
  int UpcomingReferencePeriods() const override { return look_ahead_; }
  void SetUpcomingReferences(std::vector<std::vector<double>> trajectory_k) override {
    upcoming_ = std::move(trajectory_k);
  }
  Setpoints Step(int64_t time_s, const Measurement&, const Forecasts&,
                 const std::vector<double>& references_k) override {
    given[time_s] = references_k;
    if (!upcoming_.empty()) upcoming[time_s] = upcoming_;
    upcoming_.clear();
    Setpoints s;
    s.time_s = time_s;
    s.valid_until_s = time_s + 900;
    s.supply_temperature_k = K(20.0);
    return s;
  }
  std::map<int64_t, std::vector<double>> given;
  std::map<int64_t, std::vector<std::vector<double>>> upcoming;

 private:
  int look_ahead_;
  std::vector<std::vector<double>> upcoming_;
};

TEST(ClosedLoop, AControllerThatLooksAheadIsToldTheScheduleAndAThermostatIsNot) {
  const HouseConfig& house = testing::DefaultHouse();
  const int n = static_cast<int>(house.rooms.size());
  Scenario s = OneDay(n);
  ASSERT_TRUE(ApplySchedule(Setback(n), n, &s).ok());
  ClosedLoopOptions options;
  RecordingController mpc(8), thermostat(0);
  StatusOr<ClosedLoopResult> a = RunClosedLoop(house, s, mpc, options);
  StatusOr<ClosedLoopResult> b = RunClosedLoop(house, s, thermostat, options);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(thermostat.upcoming.empty());
  const int64_t quarter_to_six = kMonday + 4 * 3600 + 2700;  // 05:45 local
  EXPECT_EQ(thermostat.given.at(quarter_to_six)[0], K(18));
  const auto& ahead = mpc.upcoming.at(quarter_to_six);
  ASSERT_EQ(ahead.size(), 8u);
  EXPECT_EQ(ahead[0][0], K(18));
  EXPECT_EQ(ahead[1][0], K(21));  // 06:00
  // The KPIs judge against the reference in force: the rooms cool from their steady 18 C
  // start with the heat pump off, and more so against 21 C from 06:00.
  EXPECT_GT(a->kpis.discomfort_cold_kh, 0.0);
  EXPECT_EQ(a->kpis.discomfort_kh, b->kpis.discomfort_kh);
  // Without the schedule the references are news when they happen: nothing ahead.
  Scenario plain = OneDay(n);
  RecordingController again(8);
  ASSERT_TRUE(RunClosedLoop(house, plain, again, options).ok());
  EXPECT_TRUE(again.upcoming.empty());
}

}  // namespace
}  // namespace heatmpc
