#include "core/control/control_loop.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

#include "core/common/units.h"
#include "core/control/planners.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

constexpr int64_t kT0 = 1609459200;  // 2021-01-01T00:00:00Z

std::unique_ptr<ControlLoop> MakeLoop(ControlLoopOptions options = {},
                                      ControlLoopPlanners planners = {},
                                      const HouseConfig& house = testing::DefaultHouse()) {
  auto loop = ControlLoop::Create(house, options, std::move(planners));
  EXPECT_TRUE(loop.ok()) << loop.status().message();
  return std::move(loop).value();
}

// The default house without the room check, for tests that count or record the flex
// planner's calls (the check may plan a second time).
HouseConfig HouseWithoutRoomCheck() {
  HouseConfig house = testing::DefaultHouse();
  house.flex_mpc.room_check = false;
  return house;
}

ControlStepInputs Inputs(int64_t t, double room_c, double reference_c = 21.0) {
  const int n = static_cast<int>(testing::DefaultHouse().rooms.size());
  ControlStepInputs in;
  in.time_s = t;
  in.measurement.time_s = t;
  in.measurement.room_temperature_k.assign(n, KelvinFromCelsius(room_c));
  in.measurement.outdoor_temperature_k = KelvinFromCelsius(0.0);
  in.measurement.solar_irradiance_w_m2 = 0.0;
  in.references_k.assign(n, KelvinFromCelsius(reference_c));
  return in;
}

TEST(ControlLoop, WithoutMpcLayersGivesRuleBasedFallbackWithReason) {
  ControlLoopOptions options;
  options.use_mpc = false;
  auto loop = MakeLoop(options);
  ControlLoopState state = loop->InitialState(kT0);
  ControlStepInputs in = Inputs(kT0 + 60, 19.0);
  in.measurement.room_temperature_k[3] = KelvinFromCelsius(23.0);  // room 0.4 is warm
  auto result = loop->Step(in, &state);
  ASSERT_TRUE(result.ok()) << result.status().message();
  const Setpoints& s = result->setpoints;
  EXPECT_EQ(s.source, SetpointSource::kFallback);
  EXPECT_FALSE(s.reason.empty());
  EXPECT_EQ(s.time_s, kT0);
  EXPECT_EQ(s.valid_until_s, kT0 + 900);
  EXPECT_TRUE(s.heat_pump_on);
  EXPECT_TRUE(s.valves_open[0]);
  EXPECT_FALSE(s.valves_open[3]);
  EXPECT_GE(s.supply_temperature_k, KelvinFromCelsius(20.0));
  EXPECT_LE(s.supply_temperature_k, KelvinFromCelsius(35.0));
  EXPECT_TRUE(result->hourly_ran);
  EXPECT_EQ(state.last_step_s, kT0);
}

TEST(ControlLoop, NeverRewritesAnIssuedSlot) {
  auto loop = MakeLoop();
  ControlLoopState state = loop->InitialState(kT0);
  ASSERT_TRUE(loop->Step(Inputs(kT0 + 100, 20.0), &state).ok());
  const ControlLoopState before = state;
  auto again = loop->Step(Inputs(kT0 + 800, 20.0), &state);
  EXPECT_EQ(again.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(EncodeControlLoopState(state), EncodeControlLoopState(before));
  EXPECT_TRUE(loop->Step(Inputs(kT0 + 900, 20.0), &state).ok());
}

TEST(ControlLoop, WithoutMeasurementsSetpointsAreStaleFrostSafe) {
  auto loop = MakeLoop();
  ControlLoopState state = loop->InitialState(kT0);
  ControlStepInputs in = Inputs(kT0, 15.0);
  in.measurement = Measurement{};  // nothing measured, ever
  auto result = loop->Step(in, &state);
  ASSERT_TRUE(result.ok());
  EXPECT_TRUE(result->setpoints.stale);
  EXPECT_EQ(result->setpoints.source, SetpointSource::kFallback);
  // The estimate (20 C) is above the frost reference: no heating needed yet.
  EXPECT_FALSE(result->setpoints.heat_pump_on);

  // Measurements stop for longer than stale_after_s: stale again.
  ControlLoopState s2 = loop->InitialState(kT0);
  ASSERT_TRUE(loop->Step(Inputs(kT0, 20.0), &s2).ok());
  ControlStepInputs late = Inputs(kT0 + 2 * 3600, 20.0);
  late.measurement.time_s = kT0;  // the newest sample is two hours old
  auto r2 = loop->Step(late, &s2);
  ASSERT_TRUE(r2.ok());
  EXPECT_TRUE(r2->setpoints.stale);
}

TEST(ControlLoop, NeverRestartsInsideMinimumOffTime) {
  ControlLoopOptions options;
  options.use_mpc = false;
  auto loop = MakeLoop(options);
  ControlLoopState state = loop->InitialState(kT0);
  // Warm house: the rule turns the heat pump off.
  ASSERT_TRUE(loop->Step(Inputs(kT0, 20.0), &state).ok());  // on (20 < 21)
  ASSERT_TRUE(state.heat_pump_on);
  // Stay on through the minimum on-time, then go off when warm.
  int64_t t = kT0 + 900;
  for (; t < kT0 + 3600; t += 900) ASSERT_TRUE(loop->Step(Inputs(t, 23.0), &state).ok());
  auto off = loop->Step(Inputs(t, 23.0), &state);
  ASSERT_TRUE(off.ok());
  ASSERT_FALSE(off->setpoints.heat_pump_on);
  const int64_t off_at = t;
  // Cold again at once: the restart is held for 3 h.
  for (t += 900; t < off_at + 10800; t += 900) {
    auto r = loop->Step(Inputs(t, 18.0), &state);
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r->setpoints.heat_pump_on) << "restart at +" << (t - off_at) << " s";
    EXPECT_NE(r->setpoints.reason.find("minimum off-time"), std::string::npos);
  }
  auto restart = loop->Step(Inputs(t, 18.0), &state);
  ASSERT_TRUE(restart.ok());
  EXPECT_TRUE(restart->setpoints.heat_pump_on);
}

TEST(ControlLoop, StateRoundTripsExactlyAndResumesIdentically) {
  ControlLoopOptions options;
  options.use_mpc = false;
  auto loop = MakeLoop(options);
  ControlLoopState state = loop->InitialState(kT0);
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(loop->Step(Inputs(kT0 + k * 900, 20.0 + 0.1 * k), &state).ok());
  }
  BudgetPlan plan;
  plan.computed_at_s = kT0;
  // The second point as a per-room plan makes it: heat per room.
  plan.points = {{kT0, 2000.5, 600.25, 300.0, 300.25, true, 0.62, 294.0, 296.5, {}, 0.0, 0.55},
                 {kT0 + 3600,
                  900.0,
                  300.0,
                  300.0,
                  0.0,
                  true,
                  0.7,
                  294.1,
                  296.4,
                  {600.5, 0.0, 299.5},
                  420.125,
                  0.6}};
  plan.energy_cost_dkk = 12.5;
  plan.export_income_dkk = 0.25;
  plan.tracking_cost_dkk = 3.25;
  plan.outcome = SolveOutcome::kBudgetReached;
  plan.solve_time_ms = 4.5;
  plan.mean_reference_k = 294.15;
  plan.source = "a source with spaces %";
  state.plan = plan;
  // A valve judged not following, with its reason and the state it is stuck in.
  ActuatorFollowing stuck;
  stuck.actuator = "valve:0.7";
  stuck.mismatch_since_s = kT0 + 900;
  stuck.not_following = true;
  stuck.observed_open = false;
  stuck.mismatch_s = 4500;
  stuck.last_sample_s = kT0 + 7200;
  stuck.reason = "valve of room 0.7 closed for 90 min, commanded open: it may be stuck";
  ActuatorFollowing supply;
  supply.actuator = "supply";
  supply.last_running_s = kT0 + 1800;
  state.following.actuators = {stuck, supply};
  const std::string text = EncodeControlLoopState(state);
  auto restored = DecodeControlLoopState(text);
  ASSERT_TRUE(restored.ok()) << restored.status().message();
  EXPECT_EQ(EncodeControlLoopState(*restored), text);
  ASSERT_TRUE(restored->plan.has_value());
  EXPECT_EQ(restored->plan->export_income_dkk, 0.25);
  EXPECT_EQ(restored->plan->points[1].export_power_w, 420.125);
  EXPECT_EQ(restored->plan->points[0].export_price_dkk_per_kwh, 0.55);
  ASSERT_EQ(restored->following.actuators.size(), 2u);
  EXPECT_EQ(restored->following.actuators[0].reason, stuck.reason);
  EXPECT_EQ(restored->following.actuators[0].mismatch_since_s, kT0 + 900);
  EXPECT_EQ(restored->following.actuators[0].observed_open, std::optional<bool>(false));
  EXPECT_EQ(restored->following.actuators[0].mismatch_s, 4500);
  EXPECT_EQ(restored->following.actuators[0].last_sample_s, std::optional<int64_t>(kT0 + 7200));
  EXPECT_FALSE(restored->following.actuators[1].last_sample_s.has_value());
  EXPECT_EQ(restored->following.actuators[1].last_running_s, std::optional<int64_t>(kT0 + 1800));
  EXPECT_FALSE(restored->following.actuators[0].last_running_s.has_value());
  EXPECT_FALSE(restored->following.actuators[1].mismatch_since_s.has_value());
  EXPECT_TRUE(restored->ekf == state.ekf);
  EXPECT_EQ(restored->plan->source, "a source with spaces %");
  EXPECT_EQ(restored->plan->outcome, SolveOutcome::kBudgetReached);
  ASSERT_EQ(restored->plan->points.size(), 2u);
  EXPECT_TRUE(restored->plan->points[0].room_heat_power_w.empty());
  EXPECT_EQ(restored->plan->points[1].room_heat_power_w, (std::vector<double>{600.5, 0.0, 299.5}));

  ControlLoopState a = state, b = *restored;
  auto ra = loop->Step(Inputs(kT0 + 10 * 900, 21.5), &a);
  auto rb = loop->Step(Inputs(kT0 + 10 * 900, 21.5), &b);
  ASSERT_TRUE(ra.ok() && rb.ok());
  EXPECT_TRUE(a.ekf == b.ekf);
  EXPECT_EQ(ra->setpoints.valves_open, rb->setpoints.valves_open);

  EXPECT_FALSE(DecodeControlLoopState(text.substr(0, text.size() / 2)).ok());
  EXPECT_FALSE(DecodeControlLoopState("garbage").ok());
}

TEST(ControlLoop, MissedSlotsArePredictedAndSaidSo) {
  auto loop = MakeLoop();
  ControlLoopState state = loop->InitialState(kT0);
  ASSERT_TRUE(loop->Step(Inputs(kT0, 20.0), &state).ok());
  auto r = loop->Step(Inputs(kT0 + 4 * 900, 20.0), &state);
  ASSERT_TRUE(r.ok());
  bool said = false;
  for (const std::string& note : r->notes)
    said = said || note.find("missed slot") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_EQ(state.ekf.time_s, kT0 + 4 * 900);
}

TEST(ControlLoop, RejectsWrongReferenceCount) {
  auto loop = MakeLoop();
  ControlLoopState state = loop->InitialState(kT0);
  ControlStepInputs in = Inputs(kT0, 20.0);
  in.references_k.pop_back();
  EXPECT_EQ(loop->Step(in, &state).status().code(), StatusCode::kInvalidArgument);
}

// The state the server aborted in: flex_off at 01:00 and 01:15, a reference change at 01:30
// replanned inside the hour and switched the heat pump on; another change at 01:45 replans
// the hour that started before the switch. The plan must keep the minimum on-time.
TEST(ControlLoop, ReplanAfterASwitchInsideTheHourKeepsTheMinimumOnTime) {
  auto loop = MakeLoop();
  ControlLoopState state = loop->InitialState(kT0);
  ASSERT_TRUE(loop->Step(Inputs(kT0, 21.0), &state).ok());
  ASSERT_TRUE(state.plan.has_value());
  const int64_t switched_s = kT0 + 3600 + 1800;  // 01:30
  state.last_hourly_s = kT0 + 3600;
  state.last_step_s = switched_s;
  state.heat_pump_on = true;
  state.heat_pump_switched_s = switched_s;
  auto r = loop->Step(Inputs(kT0 + 3600 + 2700, 21.0, 22.5), &state);  // 01:45, references up
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_TRUE(r->hourly_ran) << "the reference change replans";
  ASSERT_TRUE(r->plan.has_value());
  ASSERT_GE(r->plan->points.size(), 2u);
  EXPECT_EQ(r->plan->points[0].time_s, kT0 + 3600);
  EXPECT_TRUE(r->plan->points[0].heat_pump_on) << "on since 01:30";
  EXPECT_TRUE(r->plan->points[1].heat_pump_on) << "the minimum on-time reaches 02:30";
  EXPECT_TRUE(r->setpoints.heat_pump_on);
  EXPECT_EQ(r->setpoints.source, SetpointSource::kComfortMpc) << r->setpoints.reason;
}

class ThrowingFlexPlanner : public FlexPlanner {
 public:
  StatusOr<BudgetPlan> Plan(const FlexPlanRequest&) const override {
    throw std::length_error("vector<bool>::_M_fill_insert");
  }
};
class ThrowingComfortPlanner : public ComfortPlanner {
 public:
  StatusOr<ComfortDecision> Decide(const ComfortMpcInputs&,
                                   const ComfortMpcOptions&) const override {
    throw std::runtime_error("comfort solver defect");
  }
};
// Plans the heat pump on at 2 kW for every hour: the comfort layer always runs.
class AlwaysOnFlexPlanner : public FlexPlanner {
 public:
  StatusOr<BudgetPlan> Plan(const FlexPlanRequest& r) const override {
    BudgetPlan plan;
    for (size_t h = 0; h < r.input.flex.price_dkk_per_kwh.size(); ++h) {
      BudgetPoint p;
      p.time_s = r.hour_start_s + static_cast<int64_t>(h) * 3600;
      p.heat_power_w = 2000.0;
      p.heat_pump_on = true;
      plan.points.push_back(p);
    }
    return plan;
  }
};

TEST(ControlLoop, AThrowingFlexPlannerGivesAFallbackWithTheReason) {
  auto loop = MakeLoop({}, {std::make_shared<ThrowingFlexPlanner>(), nullptr});
  ControlLoopState state = loop->InitialState(kT0);
  auto r = loop->Step(Inputs(kT0, 20.0), &state);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->setpoints.source, SetpointSource::kFallback);
  EXPECT_NE(r->setpoints.reason.find("flex MPC raised an exception"), std::string::npos)
      << r->setpoints.reason;
  EXPECT_NE(r->setpoints.reason.find("_M_fill_insert"), std::string::npos);
  EXPECT_TRUE(r->setpoints.heat_pump_on) << "20 C against 21 C: the rule heats";
  // The next step tries the MPC again (and fails again, with the same reason).
  auto next = loop->Step(Inputs(kT0 + 3600, 20.0), &state);
  ASSERT_TRUE(next.ok());
  EXPECT_TRUE(next->hourly_ran);
  EXPECT_EQ(next->setpoints.source, SetpointSource::kFallback);
}

TEST(ControlLoop, AThrowingComfortPlannerGivesAFallbackWithTheReason) {
  auto loop = MakeLoop(
      {}, {std::make_shared<AlwaysOnFlexPlanner>(), std::make_shared<ThrowingComfortPlanner>()});
  ControlLoopState state = loop->InitialState(kT0);
  auto r = loop->Step(Inputs(kT0, 20.0), &state);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->setpoints.source, SetpointSource::kFallback);
  EXPECT_NE(r->setpoints.reason.find("comfort MPC failed: comfort MPC raised an exception: "
                                     "comfort solver defect"),
            std::string::npos)
      << r->setpoints.reason;
}

TEST(ControlLoop, FailSafeStepGivesTheRuleUnderTheSwitchingGuard) {
  auto loop = MakeLoop();
  ControlLoopState state = loop->InitialState(kT0);
  auto r = loop->FailSafeStep(Inputs(kT0, 19.0), &state, "boom");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->setpoints.source, SetpointSource::kFallback);
  EXPECT_EQ(r->setpoints.reason, "control step failed: boom");
  EXPECT_TRUE(r->setpoints.heat_pump_on);
  EXPECT_EQ(state.last_step_s, kT0);
  EXPECT_TRUE(state.heat_pump_on);
  EXPECT_EQ(loop->FailSafeStep(Inputs(kT0 + 10, 19.0), &state, "again").status().code(),
            StatusCode::kFailedPrecondition)
      << "a slot is never stepped twice";
  // Switched off by the rule (warm), a fail-safe restart inside the minimum off-time is held.
  for (int64_t t = kT0 + 900; t <= kT0 + 3600; t += 900) {
    ASSERT_TRUE(loop->FailSafeStep(Inputs(t, 23.0), &state, "x").ok());
  }
  ASSERT_FALSE(state.heat_pump_on);
  auto cold = loop->FailSafeStep(Inputs(kT0 + 4500, 18.0), &state, "x");
  ASSERT_TRUE(cold.ok());
  EXPECT_FALSE(cold->setpoints.heat_pump_on);
  EXPECT_NE(cold->setpoints.reason.find("minimum off-time"), std::string::npos);
  // Unusable references: frost-safe instead of a crash.
  ControlStepInputs broken = Inputs(kT0 + 5400, 10.0);
  broken.references_k.clear();
  broken.measurement.room_temperature_k.clear();
  EXPECT_TRUE(loop->FailSafeStep(broken, &state, "x").ok());
}

// The hierarchy's normal path with the real MPCs: a cold house at a cheap hour gets the
// comfort MPC's valves and supply temperature; a warm house when the current hour is dear
// and the next hours cheap gets "flex_off" (the plan has the heat pump off now).
TEST(ControlLoop, MpcPathGivesComfortMpcSetpointsWhenCold) {
  auto loop = MakeLoop();
  ControlLoopState state = loop->InitialState(kT0);
  ControlStepInputs in = Inputs(kT0, 19.5);
  in.forecasts.prices = {{kT0, 0.2}};
  auto r = loop->Step(in, &state);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->setpoints.source, SetpointSource::kComfortMpc) << r->setpoints.reason;
  EXPECT_TRUE(r->setpoints.heat_pump_on);
  EXPECT_GT(std::count(r->setpoints.valves_open.begin(), r->setpoints.valves_open.end(), true), 0);
  ASSERT_TRUE(r->plan.has_value());
  EXPECT_TRUE(r->plan->points.front().heat_pump_on);
  EXPECT_EQ(r->plan->outcome, SolveOutcome::kOptimal);
  EXPECT_GT(r->setpoints.solve_time_ms, 0.0);
  EXPECT_GE(r->step_time_ms, r->setpoints.solve_time_ms);
}

TEST(ControlLoop, MpcPathGivesFlexOffWhenWarmAndTheHourIsDear) {
  auto loop = MakeLoop();
  ControlLoopState state = loop->InitialState(kT0);
  // A house that has been warm for a while: floors at 24 C, rooms at 21.8 C.
  const int n = static_cast<int>(testing::DefaultHouse().rooms.size());
  state.ekf.mean.head(n).setConstant(KelvinFromCelsius(24.0));
  state.ekf.mean.segment(n, n).setConstant(KelvinFromCelsius(21.8));  // rooms
  state.kf.mean.head<2>() << KelvinFromCelsius(24.0), KelvinFromCelsius(21.8);
  ControlStepInputs in = Inputs(kT0, 21.8);
  in.measurement.outdoor_temperature_k = KelvinFromCelsius(-8.0);  // a cold day: it must heat
  for (int h = 0; h < 48; ++h) in.forecasts.prices.push_back({kT0 + h * 3600, h < 3 ? 5.0 : 0.1});
  auto r = loop->Step(in, &state);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->setpoints.source, SetpointSource::kFlexOff) << r->setpoints.reason;
  EXPECT_FALSE(r->setpoints.heat_pump_on);
  ASSERT_TRUE(r->plan.has_value());
  EXPECT_FALSE(r->plan->points.front().heat_pump_on);
  EXPECT_TRUE(std::any_of(r->plan->points.begin(), r->plan->points.end(), [](const BudgetPoint& p) {
    return p.heat_pump_on;
  })) << "it heats later, when it is cheap";
}

// A warm house whose mean is well inside the band, one leaky room (0.7) at the bottom of
// its band, and dear hours ahead: the single-zone plan alone coasts through them (the mean
// stays in its band); the room check sees room 0.7 leave its band on the multi-zone model
// and buys heat for it. Without the check (the thesis's layers) the plan coasts.
TEST(ControlLoop, TheRoomCheckHeatsForALeakyRoomTheMeanHides) {
  const int n = static_cast<int>(testing::DefaultHouse().rooms.size());
  const int leaky = 6;  // room 0.7: 17.6 W/K to the outside on 11.9 m2
  ASSERT_EQ(testing::DefaultHouse().rooms[leaky].id, "0.7");
  auto run = [&](const HouseConfig& house, ControlStepResult* result) {
    auto loop = MakeLoop({}, {}, house);
    ControlLoopState state = loop->InitialState(kT0);
    state.ekf.mean.head(n).setConstant(KelvinFromCelsius(24.0));
    state.ekf.mean.segment(n, n).setConstant(KelvinFromCelsius(21.8));
    state.ekf.mean(leaky) = KelvinFromCelsius(21.0);
    state.ekf.mean(n + leaky) = KelvinFromCelsius(20.4);
    state.kf.mean.head<2>() << KelvinFromCelsius(24.0), KelvinFromCelsius(21.7);
    ControlStepInputs in = Inputs(kT0, 21.8);
    in.measurement.room_temperature_k[leaky] = KelvinFromCelsius(20.4);
    in.measurement.outdoor_temperature_k = KelvinFromCelsius(-8.0);
    for (int h = 0; h < 48; ++h) {
      in.forecasts.prices.push_back({kT0 + h * 3600, h < 8 ? 5.0 : 0.1});
    }
    auto r = loop->Step(in, &state);
    ASSERT_TRUE(r.ok()) << r.status().message();
    ASSERT_TRUE(r->plan.has_value());
    *result = *r;
  };
  auto heat_first_hours_j = [](const ControlStepResult& r) {
    double j = 0.0;
    for (size_t h = 0; h < 8 && h < r.plan->points.size(); ++h) {
      if (r.plan->points[h].heat_pump_on) j += r.plan->points[h].heat_power_w * 3600.0;
    }
    return j;
  };
  auto room_check_note = [](const ControlStepResult& r) {
    return std::any_of(r.notes.begin(), r.notes.end(), [](const std::string& s) {
      return s.find("room check: room 0.7") != std::string::npos;
    });
  };
  ControlStepResult without, with;
  run(HouseWithoutRoomCheck(), &without);
  run(testing::DefaultHouse(), &with);
  EXPECT_FALSE(room_check_note(without));
  EXPECT_TRUE(room_check_note(with));
  EXPECT_GT(heat_first_hours_j(with), heat_first_hours_j(without) + 3.6e6)
      << "at least 1 kWh more in the dear hours, for the room the mean hides";
}

// The room check's bound is the cold side of the band, less the margin: a leaky room on the
// same plan falls 0.5 K further below the default house's bound (reference - 0.5 + 0.3 K)
// than below a symmetric 1 K band's (reference - 1 + 0.3 K, the band before issue 30), so
// the check lifts the mean's reference by 0.5 K more and the plan buys more heat.
TEST(ControlLoop, TheRoomCheckActsOnTheColdSideOfTheBand) {
  const int n = static_cast<int>(testing::DefaultHouse().rooms.size());
  const int leaky = 6;  // room 0.7
  auto run = [&](const HouseConfig& house, ControlStepResult* result) {
    auto loop = MakeLoop({}, {}, house);
    ControlLoopState state = loop->InitialState(kT0);
    state.ekf.mean.head(n).setConstant(KelvinFromCelsius(24.0));
    state.ekf.mean.segment(n, n).setConstant(KelvinFromCelsius(21.8));
    state.ekf.mean(leaky) = KelvinFromCelsius(21.0);
    state.ekf.mean(n + leaky) = KelvinFromCelsius(20.9);
    state.kf.mean.head<2>() << KelvinFromCelsius(24.0), KelvinFromCelsius(21.75);
    ControlStepInputs in = Inputs(kT0, 21.8, 21.8);
    in.measurement.room_temperature_k[leaky] = KelvinFromCelsius(20.9);
    in.measurement.outdoor_temperature_k = KelvinFromCelsius(-4.0);
    for (int h = 0; h < 48; ++h) {
      in.forecasts.prices.push_back({kT0 + h * 3600, h < 8 ? 5.0 : 0.1});
    }
    auto r = loop->Step(in, &state);
    ASSERT_TRUE(r.ok()) << r.status().message();
    ASSERT_TRUE(r->plan.has_value());
    *result = *r;
  };
  // The shortfall the note gives for room 0.7, K; -1 without a note.
  auto shortfall_k = [](const ControlStepResult& r) {
    for (const std::string& s : r.notes) {
      const std::string key = "room check: room 0.7 would fall ";
      if (s.rfind(key, 0) == 0) return std::stod(s.substr(key.size()));
    }
    return -1.0;
  };
  auto planned_heat_j = [](const ControlStepResult& r) {
    double j = 0.0;
    for (const BudgetPoint& p : r.plan->points) j += p.heat_pump_on ? p.heat_power_w * 3600.0 : 0.0;
    return j;
  };
  HouseConfig symmetric = testing::DefaultHouse();
  symmetric.comfort.band_cold_k = symmetric.comfort.band_warm_k = 1.0;
  ControlStepResult wide, narrow;
  run(symmetric, &wide);
  run(testing::DefaultHouse(), &narrow);
  ASSERT_GT(shortfall_k(wide), 0.0) << "the leaky room falls past the wide band's bound too";
  ASSERT_GT(shortfall_k(narrow), 0.0);
  EXPECT_NEAR(shortfall_k(narrow) - shortfall_k(wide), 0.5, 0.011);
  EXPECT_GT(planned_heat_j(narrow), planned_heat_j(wide));
}

TEST(ControlLoop, EachRoomIsReportedColdOkOrWarmWithWhatTheSetpointsDo) {
  auto loop = MakeLoop();
  ControlLoopState state = loop->InitialState(kT0);
  const int n = static_cast<int>(testing::DefaultHouse().rooms.size());
  state.ekf.mean.head(n).setConstant(KelvinFromCelsius(24.0));
  state.ekf.mean.segment(n, n).setConstant(KelvinFromCelsius(21.8));  // rooms
  state.kf.mean.head<2>() << KelvinFromCelsius(24.0), KelvinFromCelsius(21.8);
  ControlStepInputs in = Inputs(kT0, 21.8);
  in.measurement.outdoor_temperature_k = KelvinFromCelsius(-8.0);
  // References 21 C. The default house's band is 0.5 K on the cold side and 1.5 K on the
  // warm side.
  in.measurement.room_temperature_k[1] = KelvinFromCelsius(20.3);  // 0.2: 0.7 K low, cold
  in.measurement.room_temperature_k[2] = KelvinFromCelsius(19.5);  // room 0.3 is cold
  in.measurement.room_temperature_k[3] = KelvinFromCelsius(22.2);  // 0.4: 1.2 K up, ok
  in.measurement.room_temperature_k[4] = KelvinFromCelsius(23.0);  // room 0.5 is warm
  for (int h = 0; h < 48; ++h) in.forecasts.prices.push_back({kT0 + h * 3600, h < 3 ? 5.0 : 0.1});
  auto r = loop->Step(in, &state);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->rooms.size(), static_cast<size_t>(n));
  ASSERT_EQ(r->setpoints.source, SetpointSource::kFlexOff);
  EXPECT_EQ(r->rooms[0].comfort, RoomComfort::kOk);
  EXPECT_TRUE(r->rooms[0].reason.empty());
  EXPECT_TRUE(r->rooms[0].measured);
  EXPECT_EQ(r->rooms[2].comfort, RoomComfort::kCold);
  EXPECT_NEAR(r->rooms[2].deviation_k, -1.5, 1e-9);
  EXPECT_NE(r->rooms[2].reason.find("the plan keeps the heat pump off this hour"),
            std::string::npos)
      << r->rooms[2].reason;
  EXPECT_NE(r->rooms[2].reason.find("it runs again from"), std::string::npos);
  ASSERT_TRUE(r->rooms[2].until_s.has_value());
  EXPECT_GE(*r->rooms[2].until_s, kT0 + 3 * 3600) << "not in the dear hours";
  EXPECT_EQ(r->rooms[4].comfort, RoomComfort::kWarm);
  EXPECT_FALSE(r->rooms[4].reason.empty());
  EXPECT_EQ(r->rooms[1].comfort, RoomComfort::kCold) << "0.7 K below: past the cold side";
  EXPECT_EQ(r->rooms[3].comfort, RoomComfort::kOk) << "1.2 K above: inside the warm side";
  EXPECT_TRUE(r->rooms[3].reason.empty());
}

// A room the estimator finds short of heat says so, with the amount, beside the reason.
TEST(ControlLoop, AColdRoomSaysHowMuchLessHeatItGetsThanModelled) {
  auto loop = MakeLoop();
  ControlLoopState state = loop->InitialState(kT0);
  const int n = static_cast<int>(testing::DefaultHouse().rooms.size());
  ASSERT_EQ(state.ekf.mean.size(), 3 * n) << "the default house estimates disturbances";
  state.ekf.mean.head(n).setConstant(KelvinFromCelsius(24.0));
  state.ekf.mean.segment(n, n).setConstant(KelvinFromCelsius(21.0));
  state.ekf.mean(2 * n + 2) = -300.0;  // room 0.3 loses 300 W the model does not know
  ControlStepInputs in = Inputs(kT0, 21.0);
  in.measurement.room_temperature_k[2] = KelvinFromCelsius(19.5);
  in.measurement.room_temperature_k[4] = KelvinFromCelsius(19.5);
  auto r = loop->Step(in, &state);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->rooms[2].comfort, RoomComfort::kCold);
  EXPECT_NE(r->rooms[2].reason.find("W less heat than its model expects"), std::string::npos)
      << r->rooms[2].reason;
  ASSERT_EQ(r->rooms[4].comfort, RoomComfort::kCold);
  EXPECT_EQ(r->rooms[4].reason.find("than its model expects"), std::string::npos)
      << r->rooms[4].reason;
  EXPECT_LT(r->estimates[2].heat_disturbance_w, -100.0);
}

// What the plan had to assume is named with the value assumed.
TEST(ControlLoop, AssumedInputsAreNamedInTheNotes) {
  auto loop = MakeLoop();
  ControlLoopState state = loop->InitialState(kT0);
  ControlStepInputs in = Inputs(kT0, 20.0);
  in.measurement.outdoor_temperature_k.reset();
  auto r = loop->Step(in, &state);
  ASSERT_TRUE(r.ok());
  const std::string notes = ::testing::PrintToString(r->notes);
  EXPECT_NE(notes.find("no outdoor temperature known (no sample, no forecast): 0.0 C assumed"),
            std::string::npos)
      << notes;
  EXPECT_NE(notes.find("no price forecast: a flat 1.00 DKK/kWh assumed"), std::string::npos)
      << notes;
}

// Fakes that record what the loop hands them.
class RecordingFlexPlanner : public FlexPlanner {
 public:
  explicit RecordingFlexPlanner(std::vector<double> heat_w) : heat_w_(std::move(heat_w)) {}
  StatusOr<BudgetPlan> Plan(const FlexPlanRequest& r) const override {
    ++calls;
    last = r;
    BudgetPlan plan;
    for (size_t h = 0; h < r.input.flex.price_dkk_per_kwh.size(); ++h) {
      BudgetPoint p;
      p.time_s = r.hour_start_s + static_cast<int64_t>(h) * 3600;
      p.heat_power_w = heat_w_[std::min(h, heat_w_.size() - 1)];
      p.heat_pump_on = true;
      plan.points.push_back(p);
    }
    return plan;
  }
  mutable int calls = 0;
  mutable FlexPlanRequest last;

 private:
  std::vector<double> heat_w_;
};
class RecordingComfortPlanner : public ComfortPlanner {
 public:
  StatusOr<ComfortDecision> Decide(const ComfortMpcInputs& r,
                                   const ComfortMpcOptions&) const override {
    last = r;
    ComfortDecision d;
    d.valves_open.assign(static_cast<size_t>(r.room_reference_k.size()), true);
    d.supply_temperature_k.assign(static_cast<size_t>(r.heat_budget_w.size()),
                                  KelvinFromCelsius(28.0));
    return d;
  }
  mutable ComfortMpcInputs last;
};

// Import and export apart (docs/flex-mpc.md): with an export rule, the flex layer gets the
// export price of the spot price behind each stored (bill's) price; a house without tariffs
// gets none, and the notes say the prices are planned as stored.
TEST(ControlLoop, TheFlexLayerGetsTheExportPriceBehindTheBillsPrice) {
  auto run = [](const HouseConfig& house, std::vector<std::string>* notes) {
    auto flex = std::make_shared<RecordingFlexPlanner>(std::vector<double>{1000.0});
    auto comfort = std::make_shared<RecordingComfortPlanner>();
    auto loop = MakeLoop({}, {flex, comfort}, house);
    ControlLoopState state = loop->InitialState(kT0);
    ControlStepInputs in = Inputs(kT0, 20.0);
    for (int h = 0; h < 48; ++h) in.forecasts.prices.push_back({kT0 + h * 3600, 2.0});
    auto r = loop->Step(in, &state);
    EXPECT_TRUE(r.ok()) << r.status().message();
    if (r.ok()) *notes = r->notes;
    return flex->last.input.flex.export_price_dkk_per_kwh;
  };
  HouseConfig house = HouseWithoutRoomCheck();
  std::vector<std::string> notes;
  EXPECT_TRUE(run(house, &notes).empty());
  auto said = [&](const char* text) {
    return std::any_of(notes.begin(), notes.end(),
                       [&](const std::string& n) { return n.find(text) != std::string::npos; });
  };
  EXPECT_TRUE(said("no tariffs in the house file")) << ::testing::PrintToString(notes);
  TariffConfig& t = house.forecast_sources.tariffs;
  t.network_tariff_dkk_per_kwh.assign(24, 0.2);
  t.other_dkk_per_kwh = 0.9;
  t.vat_factor = 1.25;
  t.export_rule = ExportRule::kSpotMinusFee;
  t.export_fee_dkk_per_kwh = 0.1;
  const std::vector<double> exports = run(house, &notes);
  ASSERT_FALSE(exports.empty());
  for (double x : exports) EXPECT_NEAR(x, 2.0 / 1.25 - 0.2 - 0.9 - 0.1, 1e-12);  // spot 0.5
  EXPECT_FALSE(said("no tariffs in the house file"));
}

// Figure 10.1: each quarter-hour of the comfort horizon tracks the plan's heat for the hour
// it lies in.
TEST(ControlLoop, TheComfortLayerTracksThePlansHeatOfEachQuarterHour) {
  auto flex = std::make_shared<RecordingFlexPlanner>(std::vector<double>{1000.0, 3000.0});
  auto comfort = std::make_shared<RecordingComfortPlanner>();
  auto loop = MakeLoop({}, {flex, comfort}, HouseWithoutRoomCheck());
  ControlLoopState state = loop->InitialState(kT0);
  for (int64_t t = kT0; t <= kT0 + 1800; t += 900) {
    auto r = loop->Step(Inputs(t, 20.0), &state);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_EQ(r->setpoints.source, SetpointSource::kComfortMpc);
  }
  // At 00:30 the horizon is 00:30, 00:45, 01:00, 01:15.
  EXPECT_EQ(comfort->last.heat_budget_w, Eigen::Vector4d(1000.0, 1000.0, 3000.0, 3000.0));
  EXPECT_EQ(static_cast<size_t>(comfort->last.room_reference_k.size()),
            testing::DefaultHouse().rooms.size());
  EXPECT_EQ(state.last_setpoints.planned_heat_power_w, 1000.0);
}

// Issue 16, item 11: with a schedule, the flex MPC tracks the area-weighted mean reference
// in force at the end of each of its hours and the comfort MPC each room's at the end of
// each of its steps, so the house is warm when a setback ends.
TEST(ControlLoop, PlansWithTheScheduledReferencesOverBothHorizons) {
  auto flex = std::make_shared<RecordingFlexPlanner>(std::vector<double>{2000.0});
  auto comfort = std::make_shared<RecordingComfortPlanner>();
  auto loop = MakeLoop({}, {flex, comfort}, HouseWithoutRoomCheck());
  const int64_t t = kT0 + 2 * 3600 + 1800;  // 02:30
  ControlStepInputs in = Inputs(t, 18.0, 18.0);
  const size_t n = in.references_k.size();
  // 18 C until 03:15, then 21 C in every room but the first, which stays at 18 C.
  std::vector<double> morning(n, KelvinFromCelsius(21.0));
  morning[0] = KelvinFromCelsius(18.0);
  for (int j = 0; j < loop->ReferenceTrajectorySlots(); ++j) {
    in.reference_trajectory_k.push_back(j < 3 ? in.references_k : morning);
  }
  ControlLoopState state = loop->InitialState(t);
  auto r = loop->Step(in, &state);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->setpoints.source, SetpointSource::kComfortMpc);
  const HouseConfig& house = testing::DefaultHouse();
  double area_m2 = 0.0;
  for (const RoomConfig& room : house.rooms) area_m2 += room.floor_area_m2;
  const double morning_mean_k =
      KelvinFromCelsius(21.0) - 3.0 * house.rooms[0].floor_area_m2 / area_m2;
  // Hours from 02:00: the first ends at 03:00 (18 C), the others after 03:15.
  const std::vector<double>& mean = flex->last.input.flex.reference_k;
  ASSERT_EQ(mean.size(), static_cast<size_t>(house.flex_mpc.horizon_steps));
  EXPECT_NEAR(mean[0], KelvinFromCelsius(18.0), 1e-9);
  for (size_t h = 1; h < mean.size(); ++h) EXPECT_NEAR(mean[h], morning_mean_k, 1e-9) << h;
  // Comfort steps end at 02:45, 03:00, 03:15, 03:30.
  auto column = [](const Eigen::MatrixXd& m, int j) {
    return std::vector<double>(m.col(j).data(), m.col(j).data() + m.rows());
  };
  const Eigen::MatrixXd& steps = comfort->last.room_reference_per_step_k;
  ASSERT_EQ(steps.cols(), 4);
  EXPECT_EQ(column(steps, 0), in.references_k);
  EXPECT_EQ(column(steps, 1), in.references_k);
  EXPECT_EQ(column(steps, 2), morning);
  EXPECT_EQ(column(steps, 3), morning);
  const Eigen::VectorXd& now_k = comfort->last.room_reference_k;  // the ones in force now
  EXPECT_EQ(std::vector<double>(now_k.data(), now_k.data() + now_k.size()), in.references_k);

  // Without a trajectory both hold the current references, as before schedules.
  ControlLoopState plain = loop->InitialState(t);
  ASSERT_TRUE(loop->Step(Inputs(t, 18.0, 18.0), &plain).ok());
  EXPECT_EQ(comfort->last.room_reference_per_step_k.size(), 0);
  for (double m : flex->last.input.flex.reference_k) EXPECT_NEAR(m, KelvinFromCelsius(18.0), 1e-9);
}

TEST(ControlLoop, RefusesATrajectoryEntryWithoutOneFiniteReferencePerRoom) {
  auto loop = MakeLoop();
  ControlStepInputs in = Inputs(kT0, 20.0);
  in.reference_trajectory_k = {in.references_k, std::vector<double>(2, 294.0)};
  ControlLoopState state = loop->InitialState(kT0);
  EXPECT_EQ(loop->Step(in, &state).status().code(), StatusCode::kInvalidArgument);
}

TEST(ControlLoop, ReplansAtEachNewHourAndWhenReferencesChangeOnly) {
  auto flex = std::make_shared<RecordingFlexPlanner>(std::vector<double>{2000.0});
  auto loop =
      MakeLoop({}, {flex, std::make_shared<RecordingComfortPlanner>()}, HouseWithoutRoomCheck());
  ControlLoopState state = loop->InitialState(kT0);
  ASSERT_TRUE(loop->Step(Inputs(kT0, 20.0), &state).ok());        // 00:00 new hour
  ASSERT_TRUE(loop->Step(Inputs(kT0 + 900, 20.0), &state).ok());  // 00:15 same plan
  EXPECT_EQ(flex->calls, 1);
  auto changed = loop->Step(Inputs(kT0 + 1800, 20.0, 22.0), &state);  // 00:30 references up
  ASSERT_TRUE(changed.ok());
  EXPECT_EQ(flex->calls, 2);
  EXPECT_TRUE(changed->hourly_ran);
  ASSERT_TRUE(loop->Step(Inputs(kT0 + 2700, 20.0, 22.0), &state).ok());  // 00:45 unchanged
  EXPECT_EQ(flex->calls, 2);
  ASSERT_TRUE(loop->Step(Inputs(kT0 + 3600, 20.0, 22.0), &state).ok());  // 01:00 new hour
  EXPECT_EQ(flex->calls, 3);
}

// States stored by the first release (format v2) still restore.
TEST(ControlLoop, StatesOfTheFirstReleaseStillDecode) {
  ControlLoopOptions options;
  options.use_mpc = false;
  auto loop = MakeLoop(options);
  ControlLoopState state = loop->InitialState(kT0);
  ASSERT_TRUE(loop->Step(Inputs(kT0, 20.0), &state).ok());
  BudgetPlan plan;
  plan.computed_at_s = kT0;
  plan.points = {{kT0, 2000.0, 600.0, 300.0, 300.0, true, 0.62, 294.0, 296.5, {}, 0.0, 0.0}};
  plan.source = "flex_mpc";
  state.plan = plan;
  std::string text = EncodeControlLoopState(state);
  // The v2 plan line had "proven" (1) where v3 has the outcome, a reason after the source,
  // and no baseline estimate after the point count.
  text.replace(text.find("v3"), 2, "v2");
  const size_t plan_at = text.find("\nplan ") + 1;
  std::string line = text.substr(plan_at, text.find('\n', plan_at) - plan_at);
  std::vector<std::string> f;
  for (size_t a = 0, b; a <= line.size(); a = b + 1) {
    b = line.find(' ', a);
    if (b == std::string::npos) b = line.size();
    f.push_back(line.substr(a, b - a));
  }
  ASSERT_EQ(f.size(), 12u);
  f.resize(10);
  f[6] = "1";
  f.insert(f.begin() + 9, "%");
  std::string v2_line = f[0];
  for (size_t i = 1; i < f.size(); ++i) v2_line += " " + f[i];
  text.replace(plan_at, line.size(), v2_line);
  auto restored = DecodeControlLoopState(text);
  ASSERT_TRUE(restored.ok()) << restored.status().message() << "\n" << text;
  EXPECT_EQ(restored->plan->outcome, SolveOutcome::kOptimal);
  EXPECT_EQ(restored->plan->points.size(), 1u);
  EXPECT_TRUE(restored->ekf == state.ekf);
}

}  // namespace
}  // namespace heatmpc

namespace heatmpc {
namespace {

// flex_mpc.upper_layer "per_room": the hourly plan is made for every room (source
// room_plan, heat per room summing to the hour's heat), and in the quarters the pump runs
// the valves of rooms the plan gives no heat stay closed unless they are cooling.
TEST(ControlLoop, PerRoomPlanSharesTheHoursHeatAndClosesTheRoomsItLeavesOut) {
  HouseConfig house = testing::DefaultHouse();
  house.flex_mpc.upper_layer = UpperLayer::kPerRoom;
  auto loop = MakeLoop({}, {}, house);
  ControlLoopState state = loop->InitialState(kT0);
  const int n = static_cast<int>(house.rooms.size());
  int plans = 0, heating_quarters = 0;
  std::optional<BudgetPlan> plan;
  for (int k = 0; k < 12; ++k) {
    ControlStepInputs in = Inputs(kT0 + k * 900, 21.0);
    in.measurement.outdoor_temperature_k = KelvinFromCelsius(-6.0);
    StatusOr<ControlStepResult> r = loop->Step(in, &state);
    ASSERT_TRUE(r.ok()) << r.status().message();
    if (r->plan) {
      ++plans;
      plan = r->plan;
      EXPECT_EQ(plan->source, "room_plan");
      EXPECT_TRUE(plan->proven_optimal());
      for (const BudgetPoint& p : plan->points) {
        ASSERT_EQ(p.room_heat_power_w.size(), static_cast<size_t>(n));
        double sum_w = 0.0;
        for (double q : p.room_heat_power_w) sum_w += q;
        EXPECT_NEAR(sum_w, p.heat_power_w, 1e-6);
      }
    }
    ASSERT_TRUE(plan.has_value());
    const BudgetPoint* now = plan->PointAt(in.time_s);
    ASSERT_NE(now, nullptr);
    if (!r->setpoints.heat_pump_on || r->setpoints.source != SetpointSource::kComfortMpc) continue;
    ++heating_quarters;
    for (int i = 0; i < n; ++i) {
      if (now->room_heat_power_w[i] < 0.02 * now->heat_power_w) {
        EXPECT_FALSE(r->setpoints.valves_open[i]) << "room " << house.rooms[i].id << " slot " << k;
      }
    }
  }
  EXPECT_GE(plans, 3);
  EXPECT_GT(heating_quarters, 0);
}

}  // namespace
}  // namespace heatmpc
