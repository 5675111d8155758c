// The control loop with the grid operator's limits (ControlStepInputs::grid_limits): a
// locked quarter-hour has the heat pump off whatever produced the setpoint (comfort MPC,
// fallback, frost-safe heating, excitation day), a lock overrides the minimum on-time and
// counts as off time for the minimum off-time, a cap lowers the supply so the heat pump
// model's electric power fits it, and the plan is made with them.
#include <gtest/gtest.h>

#include <algorithm>

#include "core/common/time.h"
#include "core/common/units.h"
#include "core/control/control_loop.h"
#include "core/control/frost_safe.h"
#include "core/control/grid_limits.h"
#include "core/control/planners.h"
#include "core/model/heat_pump_model.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

constexpr int64_t kT0 = 1609459200;  // 2021-01-01T00:00:00Z, 01:00 in Denmark
constexpr int64_t kHour = 3600;

std::unique_ptr<ControlLoop> MakeLoop(bool use_mpc, ControlLoopPlanners planners = {}) {
  ControlLoopOptions options;
  options.use_mpc = use_mpc;
  auto loop = ControlLoop::Create(testing::DefaultHouse(), options, std::move(planners));
  EXPECT_TRUE(loop.ok()) << loop.status().message();
  return std::move(loop).value();
}

ControlStepInputs Inputs(int64_t t, double room_c, std::vector<GridLimitInterval> limits = {}) {
  const int n = static_cast<int>(testing::DefaultHouse().rooms.size());
  ControlStepInputs in;
  in.time_s = t;
  in.measurement.time_s = t;
  in.measurement.room_temperature_k.assign(n, KelvinFromCelsius(room_c));
  in.measurement.outdoor_temperature_k = KelvinFromCelsius(-5.0);
  in.measurement.solar_irradiance_w_m2 = 0.0;
  in.references_k.assign(n, KelvinFromCelsius(21.0));
  in.grid_limits = std::move(limits);
  return in;
}

GridLimitInterval LockFrom(int64_t from_s, int64_t to_s) { return {from_s, to_s, true, 0.0}; }

// Plans the heat pump on at 2 kW for every hour: the comfort layer always runs.
class AlwaysOnFlexPlanner : public FlexPlanner {
 public:
  StatusOr<BudgetPlan> Plan(const FlexPlanRequest& r) const override {
    BudgetPlan plan;
    for (size_t h = 0; h < r.input.flex.price_dkk_per_kwh.size(); ++h) {
      BudgetPoint p;
      p.time_s = r.hour_start_s + static_cast<int64_t>(h) * kHour;
      p.heat_power_w = 2000.0;
      p.heat_pump_on = true;
      plan.points.push_back(p);
    }
    return plan;
  }
};

bool HasNote(const ControlStepResult& r, const std::string& text) {
  return std::any_of(r.notes.begin(), r.notes.end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

TEST(ControlLoopGridLimits, ALockedQuarterIsOffEvenWhenTheComfortMpcWouldHeat) {
  auto loop = MakeLoop(true, {std::make_shared<AlwaysOnFlexPlanner>(), nullptr});
  ControlLoopState state = loop->InitialState(kT0);
  const std::vector<GridLimitInterval> limits = {LockFrom(kT0 + kHour + 1800, kT0 + 2 * kHour)};
  for (int64_t t = kT0; t < kT0 + 3 * kHour; t += 900) {
    auto r = loop->Step(Inputs(t, 20.0, limits), &state);
    ASSERT_TRUE(r.ok()) << r.status().message();
    const bool locked = t >= kT0 + kHour + 1800 && t < kT0 + 2 * kHour;
    if (locked) {
      EXPECT_FALSE(r->setpoints.heat_pump_on) << FormatTime(t);
      EXPECT_EQ(std::count(r->setpoints.valves_open.begin(), r->setpoints.valves_open.end(), true),
                0);
      EXPECT_EQ(r->setpoints.reason.rfind("grid lock until 03:00", 0), 0u)
          << FormatTime(t) << ": " << r->setpoints.reason;
      EXPECT_TRUE(HasNote(*r, "grid lock until 03:00"));
      for (const RoomStatus& room : r->rooms) {
        if (room.comfort == RoomComfort::kCold) {
          EXPECT_EQ(room.until_s, kT0 + 2 * kHour);
          EXPECT_NE(room.reason.find("grid lock"), std::string::npos) << room.reason;
        }
      }
    } else if (t < kT0 + kHour + 1800) {
      EXPECT_TRUE(r->setpoints.heat_pump_on) << FormatTime(t);
      EXPECT_EQ(r->setpoints.source, SetpointSource::kComfortMpc) << r->setpoints.reason;
    } else {
      // After the lock: the minimum off-time (3 h) since the lock switched it off.
      EXPECT_FALSE(r->setpoints.heat_pump_on) << FormatTime(t);
      EXPECT_NE(r->setpoints.reason.find("minimum off-time"), std::string::npos)
          << r->setpoints.reason;
    }
  }
}

TEST(ControlLoopGridLimits, ALockOverridesTheMinimumOnTimeAndStartsTheMinimumOffTime) {
  auto loop = MakeLoop(false);  // the rule-based fallback: it heats whenever a room is cold
  ControlLoopState state = loop->InitialState(kT0);
  const std::vector<GridLimitInterval> limits = {LockFrom(kT0 + 1800, kT0 + 5400)};
  auto on = loop->Step(Inputs(kT0, 19.0, limits), &state);
  ASSERT_TRUE(on.ok());
  ASSERT_TRUE(on->setpoints.heat_pump_on);
  // 00:30: inside its minimum on-time (1 h), but locked.
  auto locked = loop->Step(Inputs(kT0 + 1800, 19.0, limits), &state);
  ASSERT_TRUE(locked.ok());
  EXPECT_FALSE(locked->setpoints.heat_pump_on);
  EXPECT_EQ(locked->setpoints.source, SetpointSource::kFallback);
  EXPECT_NE(locked->setpoints.reason.find("grid lock until 02:30"), std::string::npos)
      << locked->setpoints.reason;
  EXPECT_FALSE(HasNote(*locked, "minimum on-time")) << "the lock wins over the on-time";
  EXPECT_EQ(state.heat_pump_switched_s, kT0 + 1800);
  // After the lock (01:30) the room is still cold, but the heat pump stopped at 00:30.
  for (int64_t t = kT0 + 2700; t < kT0 + 1800 + 3 * kHour; t += 900) {
    auto r = loop->Step(Inputs(t, 19.0, limits), &state);
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r->setpoints.heat_pump_on) << FormatTime(t);
  }
  auto restart = loop->Step(Inputs(kT0 + 1800 + 3 * kHour, 19.0, limits), &state);
  ASSERT_TRUE(restart.ok());
  EXPECT_TRUE(restart->setpoints.heat_pump_on);
}

TEST(ControlLoopGridLimits, UnderACapTheSupplyComesDownUntilTheElectricPowerFits) {
  auto loop = MakeLoop(false);
  const HouseConfig& house = testing::DefaultHouse();
  ControlLoopState free_state = loop->InitialState(kT0), capped_state = free_state;
  auto free = loop->Step(Inputs(kT0, 17.0), &free_state);
  ASSERT_TRUE(free.ok());
  ASSERT_TRUE(free->setpoints.heat_pump_on);
  const std::vector<GridLimitInterval> caps = {{kT0, kT0 + kHour, false, 400.0}};
  auto capped = loop->Step(Inputs(kT0, 17.0, caps), &capped_state);
  ASSERT_TRUE(capped.ok());
  EXPECT_TRUE(capped->setpoints.heat_pump_on);
  EXPECT_LT(capped->setpoints.supply_temperature_k, free->setpoints.supply_temperature_k);
  EXPECT_TRUE(HasNote(*capped, "grid cap 400 W until 02:00: supply "))
      << ::testing::PrintToString(capped->notes);
  // A cap below the minimum electric power: off.
  ControlLoopState below_state = loop->InitialState(kT0);
  const std::vector<GridLimitInterval> tiny = {{kT0, kT0 + kHour, false, 100.0}};
  auto below = loop->Step(Inputs(kT0, 17.0, tiny), &below_state);
  ASSERT_TRUE(below.ok());
  EXPECT_FALSE(below->setpoints.heat_pump_on);
  EXPECT_NE(below->setpoints.reason.find("below the heat pump's minimum electric power"),
            std::string::npos);
  // Frost-safe heating obeys the same limits.
  FrostSafeInputs fs;
  fs.slot_s = kT0;
  fs.room_temperature_k.assign(house.rooms.size(), KelvinFromCelsius(12.0));
  fs.outdoor_temperature_k = KelvinFromCelsius(-5.0);
  ASSERT_TRUE(FrostSafeSetpoints(house, fs, "stale").heat_pump_on);
  fs.grid_limits = {LockFrom(kT0, kT0 + kHour)};
  const Setpoints frost = FrostSafeSetpoints(house, fs, "stale");
  EXPECT_FALSE(frost.heat_pump_on);
  EXPECT_EQ(frost.reason, "grid lock until 02:00; stale");
}

TEST(ControlLoopGridLimits, TheExcitationDayAndFrostSafeHeatingStopInALock) {
  auto loop = MakeLoop(false);
  ControlLoopState state = loop->InitialState(kT0);
  ControlStepInputs in = Inputs(kT0, 21.0, {LockFrom(kT0, kT0 + kHour)});
  in.excitation_start_s = kT0;
  auto r = loop->Step(in, &state);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->setpoints.source, SetpointSource::kExcitation);
  EXPECT_FALSE(r->setpoints.heat_pump_on);
  EXPECT_EQ(r->setpoints.reason, "grid lock until 02:00");
  // No measurement at all: frost-safe heating inside the loop, locked too.
  ControlLoopState stale_state = loop->InitialState(kT0);
  ControlStepInputs stale = Inputs(kT0, 10.0, {LockFrom(kT0, kT0 + kHour)});
  stale.measurement = Measurement{};
  auto s = loop->Step(stale, &stale_state);
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s->setpoints.stale);
  EXPECT_FALSE(s->setpoints.heat_pump_on);
  EXPECT_NE(s->setpoints.reason.find("grid lock until 02:00"), std::string::npos);
}

TEST(ControlLoopGridLimits, ThePlanIsMadeWithTheLimitsAndRemadeWhenTheyChange) {
  auto loop = MakeLoop(true);
  ControlLoopState state = loop->InitialState(kT0);
  auto first = loop->Step(Inputs(kT0, 19.5), &state);
  ASSERT_TRUE(first.ok()) << first.status().message();
  ASSERT_TRUE(first->plan.has_value());
  ASSERT_TRUE(first->plan->points[1].heat_pump_on) << "a cold house heats in the next hour";
  // A lock for the next two hours is pushed at 00:15: the plan is remade without them.
  const std::vector<GridLimitInterval> limits = {LockFrom(kT0 + kHour, kT0 + 3 * kHour),
                                                 {kT0 + 3 * kHour, kT0 + 6 * kHour, false, 600.0}};
  auto second = loop->Step(Inputs(kT0 + 900, 19.5, limits), &state);
  ASSERT_TRUE(second.ok());
  EXPECT_TRUE(HasNote(*second, "grid limits changed: flex plan recomputed"));
  ASSERT_TRUE(second->plan.has_value());
  EXPECT_FALSE(second->plan->points[1].heat_pump_on);
  EXPECT_FALSE(second->plan->points[2].heat_pump_on);
  for (int h = 3; h < 6; ++h) EXPECT_LE(second->plan->points[h].electric_power_w, 600.0 + 1e-6);
  // Unchanged limits do not replan again.
  auto third = loop->Step(Inputs(kT0 + 1800, 19.5, limits), &state);
  ASSERT_TRUE(third.ok());
  EXPECT_FALSE(third->hourly_ran);
}

TEST(ControlLoopGridLimits, RefusesAnEmptyIntervalOrANegativeCap) {
  auto loop = MakeLoop(false);
  ControlLoopState state = loop->InitialState(kT0);
  EXPECT_EQ(loop->Step(Inputs(kT0, 20.0, {LockFrom(kT0, kT0)}), &state).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(loop->Step(Inputs(kT0, 20.0, {{kT0, kT0 + 60, false, -1.0}}), &state).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace heatmpc
