#include "core/control/flex_mpc.h"

#include <gtest/gtest.h>

#include <limits>
#include <numeric>

#include "core/control/internal/flex_problem.h"
#include "core/control/internal/flex_relaxation.h"
#include "core/model/heat_pump_model.h"
#include "core/reference/flex_reference.h"
#include "tests/core/control/flex_test_support.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

using testing::DefaultHouse;
using testing::FlatDay;
using testing::HeatKwh;
using testing::MustSolve;
using testing::RandomInstance;
using testing::ScheduleOf;
using testing::WithHorizon;

// The square-root-free constraint P_h <= k0 delta + COP (c0 delta + c1 P_e + c2 P_e^2) is
// eq. 4.18 with equality at delta = 1, its inverse is eq. 4.22, it forces P_h <= 0 at
// delta = 0 (P_e = 0 by eq. 9.23), and it is concave in (P_e, delta), so the set it bounds
// is convex for fractional delta.
TEST(FlexHeatPumpCurve, SquareRootFreeFormMatchesEq418AndIsConcave) {
  const HouseConfig house = WithHorizon(DefaultHouse(), 3);
  StatusOr<SingleZoneModel> model = SingleZoneModel::Create(house.single_zone, 3600.0);
  ASSERT_TRUE(model.ok());
  FlexMpcInput in = FlatDay(3, 0.0, 1.0);
  in.ambient_temperature_k = {KelvinFromCelsius(-10.0), KelvinFromCelsius(0.0),
                              KelvinFromCelsius(10.0)};
  in.supply_temperature_k = KelvinFromCelsius(35.0);
  StatusOr<FlexProblem> p = BuildFlexProblem(house, *model, in);
  ASSERT_TRUE(p.ok());
  HeatPumpModel hp(house.heat_pump);
  for (int j = 0; j < 3; ++j) {
    const double cop =
        *HeatPumpModel::CarnotCop(in.supply_temperature_k, in.ambient_temperature_k[j]);
    EXPECT_NEAR(p->hours[j].cop_carnot, cop, 1e-12);
    for (double e_w = 250.0; e_w <= 1500.0; e_w += 125.0) {
      const double heat_w = hp.HeatPowerW(e_w, cop);
      EXPECT_NEAR(p->CurveKw(j, e_w / 1000.0, 1.0) * 1000.0, heat_w, 1e-9);
      EXPECT_NEAR(p->ElectricForHeatKw(j, heat_w / 1000.0) * 1000.0,
                  *hp.ElectricPowerForHeatW(heat_w, cop), 1e-6);
    }
    EXPECT_DOUBLE_EQ(p->CurveKw(j, 0.0, 0.0), 0.0);
    // Midpoint concavity on a grid of (P_e, delta) pairs.
    for (double e1 = 0.0; e1 <= 1.5; e1 += 0.3) {
      for (double e2 = 0.0; e2 <= 1.5; e2 += 0.3) {
        for (double d1 : {0.0, 0.3, 1.0}) {
          for (double d2 : {0.0, 0.6, 1.0}) {
            const double mid = p->CurveKw(j, 0.5 * (e1 + e2), 0.5 * (d1 + d2));
            EXPECT_GE(mid + 1e-12, 0.5 * (p->CurveKw(j, e1, d1) + p->CurveKw(j, e2, d2)));
          }
        }
      }
    }
  }
}

// The automaton the solver branches with and the linear rows of eq. 9.24 agree on every
// schedule of 8 steps for every history up to 4 steps.
TEST(FlexSwitchingRules, AgreesWithEq924OnAllSchedulesAndHistories) {
  const HouseConfig house = WithHorizon(DefaultHouse(), 8);
  int feasible = 0;
  for (int length = 0; length <= 4; ++length) {
    for (uint32_t hbits = 0; hbits < (1u << length); ++hbits) {
      std::vector<bool> history;
      for (int i = 0; i < length; ++i) history.push_back((hbits >> i) & 1u);
      FlexSwitchingRules rules(1, 3, history);
      for (uint32_t pattern = 0; pattern < 256; ++pattern) {
        std::vector<int8_t> s(8);
        for (int j = 0; j < 8; ++j) s[j] = (pattern >> j) & 1u;
        const bool expected = FlexScheduleRespectsRules(house, history, s);
        ASSERT_EQ(rules.IsFeasible(s), expected)
            << "history bits " << hbits << "/" << length << " pattern " << pattern;
        feasible += expected;
      }
    }
  }
  EXPECT_GT(feasible, 100);
  EXPECT_LT(feasible, 31 * 256);
}

// A night setback is a floor: a warm house coasting down towards 18 C costs nothing while
// the reference is 18 C, falling below it costs as before, and with one reference over the
// horizon the target is that reference (eq. 9.15 unchanged).
TEST(FlexMpc, ASetbackIsAFloorTheHouseMayCoastDownTo) {
  const int h = 12;
  const HouseConfig house = WithHorizon(DefaultHouse(), h);
  StatusOr<SingleZoneModel> model = SingleZoneModel::Create(house.single_zone, 3600.0);
  ASSERT_TRUE(model.ok());
  FlexMpcInput constant = FlatDay(h, 0.0, 1.0);
  StatusOr<FlexProblem> p = BuildFlexProblem(house, *model, constant);
  ASSERT_TRUE(p.ok());
  for (int j = 0; j < h; ++j) EXPECT_EQ(p->hours[j].reference_k, constant.reference_k[j]);

  FlexMpcInput setback = constant;
  for (int j = 0; j < 8; ++j) setback.reference_k[j] = KelvinFromCelsius(18.0);
  p = BuildFlexProblem(house, *model, setback);
  ASSERT_TRUE(p.ok());
  for (int j = 0; j < 8; ++j) {
    // The house at 21 C over a 22 C floor cools slowly: the target is its free response,
    // clamped into [18, 21] C.
    const double coast_k =
        std::clamp(p->free_room_k(j), KelvinFromCelsius(18.0), KelvinFromCelsius(21.0));
    EXPECT_NEAR(p->hours[j].reference_k, coast_k, 1e-12) << "hour " << j;
    EXPECT_GT(p->hours[j].reference_k, KelvinFromCelsius(18.0) + 0.5) << "hour " << j;
  }
  for (int j = 8; j < h; ++j) EXPECT_EQ(p->hours[j].reference_k, KelvinFromCelsius(21.0));
}

// A start cost merges on-periods, and the branch and bound stays exact with it: its plan
// is the best of every schedule the switching rules allow, each solved on its own.
TEST(FlexMpc, AStartCostMergesOnPeriodsAndStaysExact) {
  const int h = 10;
  HouseConfig house = WithHorizon(DefaultHouse(), h);
  house.heat_pump.min_off_time_s = 3600.0;  // let short off-periods be worth considering
  FlexMpcInput in = FlatDay(h, 2.0, 1.0);
  const double prices[h] = {0.3, 2.5, 0.3, 2.5, 0.3, 2.5, 0.3, 2.5, 0.3, 0.3};
  in.price_dkk_per_kwh.assign(prices, prices + h);
  in.heat_pump_on_history = {false, false, false, false};
  auto starts = [&](const FlexMpcResult& r) {
    int n = 0;
    bool previous = false;
    for (const FlexHourPlan& p : r.hours) {
      n += p.heat_pump_on && !previous;
      previous = p.heat_pump_on;
    }
    return n;
  };
  house.flex_mpc.start_cost_dkk = 0.0;
  const FlexMpcResult free_starts = MustSolve(house, in);
  house.flex_mpc.start_cost_dkk = 3.0;
  const FlexMpcResult costly = MustSolve(house, in);
  ASSERT_TRUE(costly.proven_optimal());
  EXPECT_LT(starts(costly), starts(free_starts));
  EXPECT_NEAR(costly.start_cost_dkk, 3.0 * starts(costly), 1e-12);

  StatusOr<SingleZoneModel> model = SingleZoneModel::Create(house.single_zone, 3600.0);
  ASSERT_TRUE(model.ok());
  StatusOr<FlexProblem> p = BuildFlexProblem(house, *model, in);
  ASSERT_TRUE(p.ok());
  const FlexSwitchingRules rules(p->min_on_steps, p->min_off_steps, in.heat_pump_on_history);
  double best = std::numeric_limits<double>::infinity();
  for (int mask = 0; mask < (1 << h); ++mask) {
    std::vector<int8_t> schedule(h);
    for (int j = 0; j < h; ++j) schedule[j] = (mask >> j) & 1;
    if (!rules.IsFeasible(schedule)) continue;
    const FlexRelaxationResult relaxed = SolveFlexRelaxation(*p, schedule);
    best =
        std::min(best, EvaluateFlexPlan(*p, *model, in, schedule, relaxed.heat_kw).objective_dkk);
  }
  EXPECT_NEAR(costly.objective_dkk, best, 1e-6);
}

TEST(FlexMpc, ShiftsHeatIntoTheNightValleyAndAwayFromTheEveningPeak) {
  const HouseConfig& house = DefaultHouse();
  FlexMpcInput flat = FlatDay(24, -2.0, 1.5);
  FlexMpcInput valley = flat;
  for (int j = 0; j < 24; ++j) {
    if (j < 6) valley.price_dkk_per_kwh[j] = 0.4;              // 00-06: night valley
    if (j >= 17 && j < 20) valley.price_dkk_per_kwh[j] = 4.0;  // 17-19: peak
  }
  const FlexMpcResult a = MustSolve(house, flat), b = MustSolve(house, valley);
  EXPECT_TRUE(a.proven_optimal() && b.proven_optimal())
      << SolveOutcomeName(a.outcome) << SolveOutcomeName(b.outcome);
  EXPECT_GT(HeatKwh(b, 0, 6), HeatKwh(a, 0, 6) + 1.0);
  EXPECT_LT(HeatKwh(b, 17, 20), HeatKwh(a, 17, 20) - 1.0);
  EXPECT_LT(b.energy_cost_dkk, a.energy_cost_dkk);  // the same comfort for less money
  for (const FlexHourPlan& h : b.hours) {
    EXPECT_NEAR(h.mean_room_temperature_k, h.reference_k, 1.0) << "comfort band";
  }
}

TEST(FlexMpc, NeverViolatesTheMinimumOffTimeIncludingAcrossTheHorizonStart) {
  const HouseConfig& house = DefaultHouse();
  // Just switched off after a long run, on a cold day that wants heat now: off for 2 more.
  FlexMpcInput cold = FlatDay(24, -8.0, 1.0, 20.0);
  cold.heat_pump_on_history = {true, true, true, false};
  const FlexMpcResult r = MustSolve(house, cold);
  EXPECT_FALSE(r.hours[0].heat_pump_on);
  EXPECT_FALSE(r.hours[1].heat_pump_on);
  EXPECT_TRUE(r.hours[2].heat_pump_on) << "cold: restarts as soon as allowed";
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const FlexMpcInput in = RandomInstance(24, seed);
    const FlexMpcResult x = MustSolve(house, in);
    EXPECT_TRUE(FlexScheduleRespectsRules(house, in.heat_pump_on_history, ScheduleOf(x)))
        << "seed " << seed;
  }
}

TEST(FlexMpc, PvAtNoonLowersGridImport) {
  const HouseConfig& house = DefaultHouse();
  FlexMpcInput dark = FlatDay(24, -3.0, 2.0);
  FlexMpcInput pv = dark;
  for (int j = 10; j < 15; ++j) pv.pv_power_w[j] = 1200.0;
  const FlexMpcResult a = MustSolve(house, dark), b = MustSolve(house, pv);
  double grid_a = 0.0, grid_b = 0.0;
  for (int j = 10; j < 15; ++j) {
    grid_a += a.hours[j].grid_power_w;
    grid_b += b.hours[j].grid_power_w;
    EXPECT_LE(b.hours[j].pv_used_w, 1200.0 + 1e-9);
  }
  EXPECT_LT(grid_b, grid_a - 1000.0);
  EXPECT_LT(b.grid_energy_kwh, a.grid_energy_kwh);
  EXPECT_GT(HeatKwh(b, 10, 15), HeatKwh(a, 10, 15)) << "free PV heat is used";
}

// A kWh of PV used for heating costs what it would have earned (docs/flex-mpc.md, "Import
// and export"): when PV sent to the grid earns the import price, the noon hours are no
// cheaper than any other, so the plan heats less in them than when PV is free.
TEST(FlexMpc, PvThatWouldEarnTheImportPriceIsNoCheaperThanTheGrid) {
  const HouseConfig& house = DefaultHouse();
  FlexMpcInput free_pv = FlatDay(24, -3.0, 2.0);
  for (int j = 10; j < 15; ++j) free_pv.pv_power_w[j] = 1200.0;
  FlexMpcInput paid_pv = free_pv;
  paid_pv.export_price_dkk_per_kwh.assign(24, 2.0);
  const FlexMpcResult a = MustSolve(house, free_pv), b = MustSolve(house, paid_pv);
  ASSERT_TRUE(a.proven_optimal() && b.proven_optimal());
  EXPECT_LT(HeatKwh(b, 10, 15), HeatKwh(a, 10, 15) - 0.5);
  EXPECT_EQ(a.export_income_dkk, 0.0) << "without an export price PV earns nothing";
  EXPECT_GT(b.export_income_dkk, 1.0);
  // The money the plan sees: import less export income, never more than with free PV
  // taken at the export price (the free-PV plan's exports would earn it too).
  EXPECT_LE(b.energy_cost_dkk - b.export_income_dkk, a.energy_cost_dkk + 1e-9);
}

TEST(FlexMpc, KeepsTheHeatPumpOffOnAWarmSunnyDay) {
  const HouseConfig& house = DefaultHouse();
  FlexMpcInput warm = FlatDay(24, 17.0, 1.5, 21.5);
  for (int j = 0; j < 24; ++j) {
    warm.solar_intensity[j] = (j >= 8 && j < 18) ? 0.5 : 0.0;
    warm.pv_power_w[j] = (j >= 8 && j < 18) ? 2500.0 : 0.0;
  }
  const FlexMpcResult r = MustSolve(house, warm);
  EXPECT_TRUE(r.proven_optimal());
  for (const FlexHourPlan& h : r.hours) EXPECT_FALSE(h.heat_pump_on);
  EXPECT_EQ(r.grid_energy_kwh, 0.0);
}

// Prices below zero count as zero in the optimiser (docs/flex-mpc.md): electricity is free
// then, like PV, so the plan heats in those hours, and the money reported uses the real
// negative price.
TEST(FlexMpc, NegativePricesAreFreeElectricityAndDoNotBreakTheSolver) {
  const HouseConfig& house = DefaultHouse();
  FlexMpcInput base = FlatDay(24, 0.0, 1.5);
  FlexMpcInput negative = base;
  for (int j = 2; j < 6; ++j) negative.price_dkk_per_kwh[j] = -0.8;
  const FlexMpcResult a = MustSolve(house, base), b = MustSolve(house, negative);
  EXPECT_TRUE(b.proven_optimal()) << SolveOutcomeName(b.outcome);
  EXPECT_GT(HeatKwh(b, 2, 6), HeatKwh(a, 2, 6));
  double money = 0.0;
  for (const FlexHourPlan& h : b.hours) {
    ASSERT_TRUE(std::isfinite(h.heat_power_w));
    EXPECT_GE(h.grid_power_w, 0.0);
    money += h.price_dkk_per_kwh * h.grid_power_w / 1000.0;
    if (h.heat_pump_on) {  // the plan draws the least electric power for its heat
      HeatPumpModel hp(house.heat_pump);
      const double cop = *HeatPumpModel::CarnotCop(KelvinFromCelsius(30.0), KelvinFromCelsius(0.0));
      EXPECT_GE(hp.HeatPowerW(h.electric_power_w, cop), h.heat_power_w - 1e-6);
      EXPECT_TRUE(h.electric_power_w == 250.0 ||
                  std::abs(hp.HeatPowerW(h.electric_power_w, cop) - h.heat_power_w) < 1e-6);
    }
  }
  EXPECT_NEAR(b.energy_cost_dkk, money, 1e-9);
  EXPECT_LT(b.energy_cost_dkk, a.energy_cost_dkk);
}

TEST(FlexMpc, ReturnsAFeasiblePlanFlaggedUnprovenWhenOutOfTime) {
  const HouseConfig house = WithHorizon(DefaultHouse(), 48);
  StatusOr<FlexMpc> mpc = FlexMpc::Create(house);
  ASSERT_TRUE(mpc.ok());
  FlexMpcInput in = RandomInstance(48, 7);
  StatusOr<FlexMpcResult> r = mpc->Solve(in, {.time_budget_ms = 1e-6});
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->proven_optimal());
  EXPECT_EQ(r->outcome, SolveOutcome::kBudgetReached);
  ASSERT_EQ(r->hours.size(), 48u);
  EXPECT_TRUE(FlexScheduleRespectsRules(house, in.heat_pump_on_history, ScheduleOf(*r)));
  EXPECT_LE(r->lower_bound_dkk, r->objective_dkk);
}

// The 96 h horizon is in tests/slow/flex_long_horizon_test.cc (label slow).

TEST(FlexMpc, RejectsForecastsOfTheWrongLength) {
  StatusOr<FlexMpc> mpc = FlexMpc::Create(DefaultHouse());
  ASSERT_TRUE(mpc.ok());
  FlexMpcInput in = FlatDay(23, 0.0, 1.0);
  StatusOr<FlexMpcResult> r = mpc->Solve(in);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace heatmpc

namespace heatmpc {
namespace {

// The plan's own thermostat estimate: the steady-state heat U_a (r - T_a) - s I_s bought
// every hour it is needed, at the plan's COP; a flat price makes its cost energy x price.
TEST(FlexMpc, BaselineEstimateIsTheSteadyHeatBoughtWhenNeeded) {
  const HouseConfig& house = testing::DefaultHouse();
  const FlexMpcInput flat = testing::FlatDay(24, 0.0, 1.0);
  const FlexMpcResult r = MustSolve(house, flat);
  const double heat_kw = house.single_zone.ambient_conductance_w_per_k * 21.0 / 1000.0;
  EXPECT_GT(heat_kw, 0.5);
  EXPECT_GT(r.baseline_energy_kwh, 24.0 * heat_kw / 6.0) << "COP below 6";
  EXPECT_LT(r.baseline_energy_kwh, 24.0 * heat_kw / 1.5) << "COP above 1.5";
  EXPECT_NEAR(r.baseline_cost_dkk, r.baseline_energy_kwh * 1.0, 1e-9);
  // Cheap nights, dear evenings: the plan shifts heat and pays less than the estimate.
  FlexMpcInput shifted = flat;
  for (int j = 0; j < 24; ++j) shifted.price_dkk_per_kwh[j] = (j >= 16 && j < 21) ? 4.0 : 0.5;
  const FlexMpcResult s = MustSolve(house, shifted);
  EXPECT_LT(s.energy_cost_dkk, s.baseline_cost_dkk);
}

}  // namespace
}  // namespace heatmpc
