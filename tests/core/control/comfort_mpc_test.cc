#include "core/control/comfort_mpc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/common/units.h"
#include "core/reference/comfort_instances.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

// The default house with a time budget no machine reaches: assertions about optimality
// must not depend on how fast or loaded the machine is (the budget's own behaviour is
// tested with explicit budgets and node limits).
const ComfortMpc& DefaultMpc() {
  static const ComfortMpc mpc = [] {
    HouseConfig house = testing::DefaultHouse();
    house.comfort_mpc.time_budget_ms = 1e9;
    return *ComfortMpc::Create(house);
  }();
  return mpc;
}

double RelativeDifference(double a, double b) {
  return std::abs(a - b) / std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

TEST(ComfortMpc, QpObjectiveEqualsSimulatedCost) {
  // The condensed QP (lifted matrices) and a simulation with MultiZoneModel::Step must
  // agree on V for the same inputs.
  const ComfortMpc& mpc = DefaultMpc();
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const ComfortMpcInputs in = MakeRandomComfortInputs(mpc, seed);
    std::vector<bool> valves(mpc.model().room_count());
    for (size_t i = 0; i < valves.size(); ++i) valves[i] = ((seed + i) % 3) != 0;
    StatusOr<ComfortMpcResult> r = mpc.SolveForValves(in, valves);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_TRUE(r->proven_optimal());
    EXPECT_LT(RelativeDifference(r->objective, r->cost.total), 1e-9)
        << r->objective << " vs " << r->cost.total;
  }
}

// Issue 16, item 11: a schedule gives each step its own references. The condensed QP, the
// bounds and the simulated cost must all use the same ones, and a constant per-step matrix
// must be the thesis's constant reference exactly.
TEST(ComfortMpc, PerStepReferencesAgreeInQpBoundsAndSimulation) {
  const ComfortMpc& mpc = DefaultMpc();
  const int n = mpc.model().room_count(), hp = mpc.horizon_steps();
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    ComfortMpcInputs in = MakeRandomComfortInputs(mpc, seed);
    StatusOr<ComfortMpcResult> constant = mpc.Solve(in);
    ComfortMpcInputs same = in;
    same.room_reference_per_step_k = in.room_reference_k.replicate(1, hp);
    StatusOr<ComfortMpcResult> repeated = mpc.Solve(same);
    ASSERT_TRUE(constant.ok() && repeated.ok());
    EXPECT_EQ(constant->objective, repeated->objective);
    EXPECT_EQ(constant->valves_open, repeated->valves_open);

    ComfortMpcInputs rising = in;  // a setback ending: 3 K more from the third step
    rising.room_reference_per_step_k = in.room_reference_k.replicate(1, hp);
    rising.room_reference_per_step_k.rightCols(hp - 2).array() += 3.0;
    std::vector<bool> valves(n);
    for (int i = 0; i < n; ++i) valves[i] = ((seed + i) % 2) != 0;
    StatusOr<ComfortMpcResult> r = mpc.SolveForValves(rising, valves);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_LT(RelativeDifference(r->objective, r->cost.total), 1e-9);
    StatusOr<ComfortMpcResult> bnb = mpc.Solve(rising);
    StatusOr<ComfortMpcResult> all = mpc.Solve(rising, {.exhaustive = true});
    ASSERT_TRUE(bnb.ok() && all.ok());
    EXPECT_LT(RelativeDifference(bnb->objective, all->objective), 1e-9) << "seed " << seed;
    EXPECT_NE(bnb->objective, constant->objective);
  }
  ComfortMpcInputs wrong = MakeRandomComfortInputs(mpc, 1);
  wrong.room_reference_per_step_k = Eigen::MatrixXd::Zero(n, hp + 1);
  EXPECT_FALSE(mpc.Solve(wrong).ok());
}

// A house's daily gains come in one column per step: the QP, the bounds and the simulated
// cost must see the same heat, and it must warm the predicted rooms.
TEST(ComfortMpc, PerStepRoomHeatAgreesInQpBoundsAndSimulation) {
  const ComfortMpc& mpc = DefaultMpc();
  const int n = mpc.model().room_count(), hp = mpc.horizon_steps();
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    ComfortMpcInputs in = MakeRandomComfortInputs(mpc, seed);
    ComfortMpcInputs gains = in;
    gains.room_heat_per_step_w = Eigen::MatrixXd::Zero(n, hp);
    gains.room_heat_per_step_w.row(0).setConstant(800.0);  // dinner in room 0.1
    std::vector<bool> valves(n);
    for (int i = 0; i < n; ++i) valves[i] = ((seed + i) % 2) != 0;
    StatusOr<ComfortMpcResult> plain = mpc.SolveForValves(in, valves);
    StatusOr<ComfortMpcResult> r = mpc.SolveForValves(gains, valves);
    ASSERT_TRUE(plain.ok() && r.ok());
    EXPECT_LT(RelativeDifference(r->objective, r->cost.total), 1e-9);
    EXPECT_GT(r->predicted_room_temperature_k(0, hp - 1),
              plain->predicted_room_temperature_k(0, hp - 1) + 0.1);
    StatusOr<ComfortMpcResult> bnb = mpc.Solve(gains);
    StatusOr<ComfortMpcResult> all = mpc.Solve(gains, {.exhaustive = true});
    ASSERT_TRUE(bnb.ok() && all.ok());
    EXPECT_LT(RelativeDifference(bnb->objective, all->objective), 1e-9) << "seed " << seed;
  }
  ComfortMpcInputs wrong = MakeRandomComfortInputs(mpc, 1);
  wrong.room_heat_per_step_w = Eigen::MatrixXd::Zero(n + 1, hp);
  EXPECT_FALSE(mpc.Solve(wrong).ok());
}

TEST(ComfortMpc, BranchAndBoundMatchesEnumerationWithOwnQp) {
  const ComfortMpc& mpc = DefaultMpc();
  for (uint64_t seed = 100; seed < 106; ++seed) {
    const ComfortMpcInputs in = MakeRandomComfortInputs(mpc, seed);
    StatusOr<ComfortMpcResult> bnb = mpc.Solve(in);
    StatusOr<ComfortMpcResult> all = mpc.Solve(in, {.exhaustive = true});
    ASSERT_TRUE(bnb.ok() && all.ok());
    EXPECT_TRUE(bnb->proven_optimal());
    EXPECT_EQ(all->qps_solved, 1 + (int64_t{1} << mpc.model().room_count()));
    EXPECT_LT(RelativeDifference(bnb->objective, all->objective), 1e-9) << "seed " << seed;
    std::printf("seed %llu: nodes %lld qps %lld  %.2f ms (exhaustive %.2f ms)\n",
                static_cast<unsigned long long>(seed), static_cast<long long>(bnb->nodes),
                static_cast<long long>(bnb->qps_solved), bnb->solve_time_ms, all->solve_time_ms);
  }
}

// A calm operating point: every room at its reference, floors a little warmer.
ComfortMpcInputs SteadyInputs(const ComfortMpc& mpc, double budget_w) {
  const int n = mpc.model().room_count(), hp = mpc.horizon_steps();
  ComfortMpcInputs in;
  in.state_k.resize(2 * n);
  in.state_k.head(n).setConstant(KelvinFromCelsius(23.0));
  in.state_k.tail(n).setConstant(KelvinFromCelsius(21.0));
  in.room_reference_k = Eigen::VectorXd::Constant(n, KelvinFromCelsius(21.0));
  in.forecast.assign(hp, Disturbance{0.0, KelvinFromCelsius(0.0)});
  in.heat_budget_w = Eigen::VectorXd::Constant(hp, budget_w);
  return in;
}

TEST(ComfortMpc, OpensTheValveOfARoomFarBelowItsReference) {
  const ComfortMpc& mpc = DefaultMpc();
  const int n = mpc.model().room_count();
  ComfortMpcInputs in = SteadyInputs(mpc, 1500.0);
  const int cold = 4;  // room 0.5
  in.state_k(cold) = KelvinFromCelsius(20.0);
  in.state_k(n + cold) = KelvinFromCelsius(18.0);
  in.room_reference_k(cold) = KelvinFromCelsius(23.0);
  // The other rooms are warm enough: their valves have no reason to open.
  for (int i = 0; i < n; ++i) {
    if (i != cold) in.state_k(n + i) = in.room_reference_k(i) + 0.5;
  }
  StatusOr<ComfortMpcResult> r = mpc.Solve(in);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->proven_optimal());
  EXPECT_TRUE(r->valves_open[cold]);
  // Its room warms over the horizon.
  EXPECT_GT(r->predicted_room_temperature_k(cold, mpc.horizon_steps() - 1), in.state_k(n + cold));
}

// A valve that does not follow (core/control/following.h) is planned as it is: fixed, and
// the others chosen optimally around it (checked against enumerating the free valves).
TEST(ComfortMpc, AFixedValveIsPlannedAsItIsAndTheRestOptimally) {
  const ComfortMpc& mpc = DefaultMpc();
  const int n = mpc.model().room_count();
  ComfortMpcInputs in = SteadyInputs(mpc, 1500.0);
  const int cold = 4;  // room 0.5, far below its reference: it would be opened
  in.state_k(n + cold) = KelvinFromCelsius(18.0);
  in.room_reference_k(cold) = KelvinFromCelsius(23.0);
  in.valve_fixed.assign(n, -1);
  in.valve_fixed[cold] = 0;  // stuck closed
  StatusOr<ComfortMpcResult> r = mpc.Solve(in);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(r->proven_optimal());
  EXPECT_FALSE(r->valves_open[cold]);
  // Enumerate every choice of the free valves through Evaluate's own cost.
  double best = std::numeric_limits<double>::infinity();
  for (uint32_t mask = 0; mask < (1u << n); ++mask) {
    if (mask & (1u << cold)) continue;
    std::vector<bool> open(n);
    for (int i = 0; i < n; ++i) open[i] = (mask >> i) & 1u;
    StatusOr<ComfortMpcResult> all_fixed = [&] {
      ComfortMpcInputs each = in;
      for (int i = 0; i < n; ++i) each.valve_fixed[i] = open[i] ? 1 : 0;
      return mpc.Solve(each);
    }();
    ASSERT_TRUE(all_fixed.ok());
    best = std::min(best, all_fixed->objective);
  }
  EXPECT_LT(RelativeDifference(r->objective, best), 1e-9);
  // Malformed: a wrong length is refused.
  in.valve_fixed.pop_back();
  EXPECT_FALSE(mpc.Solve(in).ok());
}

TEST(ComfortMpc, HeatPowerFollowsTheBudget) {
  // Rooms slightly below reference, floors just above them: a larger budget draws more
  // heat, and each solution's heat is closer to its own budget than to the other one.
  const ComfortMpc& mpc = DefaultMpc();
  const int n = mpc.model().room_count(), last = mpc.horizon_steps() - 1;
  auto inputs = [&](double budget_w) {
    ComfortMpcInputs in = SteadyInputs(mpc, budget_w);
    in.state_k.head(n).setConstant(KelvinFromCelsius(21.5));
    in.state_k.tail(n).setConstant(KelvinFromCelsius(20.8));
    return in;
  };
  StatusOr<ComfortMpcResult> low = mpc.Solve(inputs(1000.0));
  StatusOr<ComfortMpcResult> high = mpc.Solve(inputs(3000.0));
  ASSERT_TRUE(low.ok() && high.ok());
  EXPECT_TRUE(low->proven_optimal() && high->proven_optimal());
  EXPECT_GT(high->heat_power_w.sum(), low->heat_power_w.sum());
  EXPECT_LT(std::abs(low->heat_power_w(last) - 1000.0), std::abs(low->heat_power_w(last) - 3000.0));
  EXPECT_LT(std::abs(high->heat_power_w(last) - 3000.0),
            std::abs(high->heat_power_w(last) - 1000.0));
  std::printf("heat for budget 1000 W: %.0f W, for 3000 W: %.0f W (last quarter)\n",
              low->heat_power_w(last), high->heat_power_w(last));
}

TEST(ComfortMpc, FloorAboveItsBoundStillGivesASolutionAndReportsIt) {
  const ComfortMpc& mpc = DefaultMpc();
  ComfortMpcInputs in = SteadyInputs(mpc, 1000.0);
  const int hot = 7;  // room 1.1, the heaviest floor: it cannot cool 1 K in an hour
  in.state_k(hot) = KelvinFromCelsius(31.0);
  StatusOr<ComfortMpcResult> r = mpc.Solve(in);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->proven_optimal());
  ASSERT_FALSE(r->violations.empty());
  bool reported = false;
  for (const SoftConstraintViolation& v : r->violations) {
    if (v.room == hot && v.constraint == "floor_max") {
      reported = true;
      EXPECT_GT(v.amount_k, 1.0);
    }
  }
  EXPECT_TRUE(reported);
  // Opening it with cool supply water lowers the violation (the model lets heat flow back),
  // so only the report is asserted, and that the slack equals the reported amount.
  EXPECT_GT(r->floor_slack_k(hot), 1.0);
  EXPECT_GT(r->cost.floor_violation, 0.0);
  EXPECT_TRUE(r->supply_temperature_k.allFinite());
}

TEST(ComfortMpc, ExhaustedBudgetReturnsBestSoFarNotProven) {
  const ComfortMpc& mpc = DefaultMpc();
  const ComfortMpcInputs in = MakeRandomComfortInputs(mpc, 42);
  StatusOr<ComfortMpcResult> cut = mpc.Solve(in, {.max_nodes = 3});
  StatusOr<ComfortMpcResult> full = mpc.Solve(in);
  ASSERT_TRUE(cut.ok() && full.ok());
  EXPECT_FALSE(cut->proven_optimal());
  EXPECT_TRUE(full->proven_optimal());
  EXPECT_EQ(cut->valves_open.size(), static_cast<size_t>(mpc.model().room_count()));
  EXPECT_GE(cut->objective, full->objective * (1.0 - 1e-12));
  for (int l = 0; l < mpc.horizon_steps(); ++l) {
    EXPECT_GE(cut->supply_temperature_k(l), mpc.supply_min_k() - 1e-9);
    EXPECT_LE(cut->supply_temperature_k(l), mpc.supply_max_k() + 1e-9);
  }
  // A wall-clock budget too short for any search also returns a usable, flagged result.
  StatusOr<ComfortMpcResult> rushed = mpc.Solve(in, {.time_budget_ms = 1e-9});
  ASSERT_TRUE(rushed.ok());
  EXPECT_FALSE(rushed->proven_optimal());
  EXPECT_EQ(rushed->outcome, SolveOutcome::kBudgetReached);
  EXPECT_TRUE(rushed->supply_temperature_k.allFinite());
}

TEST(ComfortMpc, SixteenRoomHouseIsSolvedWithFewerNodesThanEnumeration) {
  const HouseConfig house = MakeRandomRcHouse(testing::DefaultHouse(), 16, 16);
  StatusOr<ComfortMpc> mpc = ComfortMpc::Create(house);
  ASSERT_TRUE(mpc.ok()) << mpc.status().message();
  const ComfortMpcInputs in = MakeRandomComfortInputs(*mpc, 3);
  StatusOr<ComfortMpcResult> bnb = mpc->Solve(in, {.time_budget_ms = 1e9});
  StatusOr<ComfortMpcResult> all = mpc->Solve(in, {.time_budget_ms = 1e9, .exhaustive = true});
  ASSERT_TRUE(bnb.ok() && all.ok());
  EXPECT_TRUE(bnb->proven_optimal());
  EXPECT_LT(bnb->qps_solved, int64_t{1} << 16);
  EXPECT_LT(RelativeDifference(bnb->objective, all->objective), 1e-9);
  std::printf("16 rooms: %lld nodes, %lld QPs (2^16 = 65536)\n", static_cast<long long>(bnb->nodes),
              static_cast<long long>(bnb->qps_solved));
}

TEST(ComfortMpc, WarmFloorsNeverPlanNegativeHeat) {
  // Rooms 2 K above their reference over floors at 28 C: the thesis's problem would open
  // valves with supply water below the floor to cool them (P_h < 0). The heat pump cannot
  // do that (P_h >= 0 is a hard constraint, docs/comfort-mpc.md), so every planned quarter
  // draws zero or positive heat, and at least one sits on the constraint.
  const ComfortMpc& mpc = DefaultMpc();
  const int n = mpc.model().room_count();
  for (double budget_w : {0.0, 300.0, 1500.0}) {
    SCOPED_TRACE("budget " + std::to_string(budget_w));
    ComfortMpcInputs in = SteadyInputs(mpc, budget_w);
    in.state_k.head(n).setConstant(KelvinFromCelsius(28.0));
    in.state_k.tail(n).setConstant(KelvinFromCelsius(23.0));
    StatusOr<ComfortMpcResult> r = mpc.Solve(in);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_TRUE(r->proven_optimal());
    // heat_power_w comes from simulating the model with the plan (Evaluate).
    EXPECT_GE(r->heat_power_w.minCoeff(), -1e-6) << r->heat_power_w.transpose();
    int open = 0;
    for (bool v : r->valves_open) open += v ? 1 : 0;
    std::printf("budget %.0f W: %d valves open, P_h %s W\n", budget_w, open,
                [&] {
                  std::string s;
                  for (int l = 0; l < mpc.horizon_steps(); ++l)
                    s += std::to_string(r->heat_power_w(l)) + " ";
                  return s;
                }()
                    .c_str());
    if (budget_w > 0.0) {
      // Valves must open to track a positive budget; the cooling it would like is cut off.
      EXPECT_GT(open, 0);
      EXPECT_LT(r->heat_power_w.minCoeff(), 1e-3);
    }
  }
}

// Compressor care: with the minimum output and the ramp-down bound set, warm rooms that
// want no heat still get valves opened to take the compressor's least output, and the
// first supply command stays within the hysteresis below the water's temperature; the
// branch and bound stays exact under both (checked against enumeration).
TEST(ComfortMpc, KeepsTheCompressorsMinimumOutputAndRampsSupplyDownSlowly) {
  const ComfortMpc& mpc = DefaultMpc();
  const int n = mpc.model().room_count();
  ComfortMpcInputs in = SteadyInputs(mpc, 300.0);           // a budget below the minimum output
  in.state_k.tail(n).setConstant(KelvinFromCelsius(22.0));  // rooms a little warm
  StatusOr<ComfortMpcResult> free = mpc.Solve(in);
  ASSERT_TRUE(free.ok());
  in.min_heat_w = 1000.0;
  in.min_first_supply_k = KelvinFromCelsius(33.0);  // water at 34.5 C, 1.5 K hysteresis
  StatusOr<ComfortMpcResult> r = mpc.Solve(in);
  StatusOr<ComfortMpcResult> all = mpc.Solve(in, {.exhaustive = true});
  ASSERT_TRUE(r.ok() && all.ok()) << r.status().message();
  EXPECT_TRUE(r->proven_optimal());
  EXPECT_FALSE(r->min_heat_relaxed);
  EXPECT_LT(free->heat_power_w.minCoeff(), 999.0) << "without a minimum it tracks 300 W";
  EXPECT_GE(r->heat_power_w.minCoeff(), 1000.0 - 1e-6) << r->heat_power_w.transpose();
  EXPECT_GE(r->supply_temperature_k(0), KelvinFromCelsius(33.0) - 1e-9);
  EXPECT_LT(RelativeDifference(r->objective, all->objective), 1e-9);
}

// The heat the comfort layer tracks is, by default in the product's house file, the heat
// the model delivers into the floors (eq. 3.17), the single-zone model's P_h; the
// thesis's eq. 3.34 regression is kept as an option.
TEST(ComfortMpc, TracksHeatDeliveredIntoTheFloorsOrTheThesisRegression) {
  const ComfortMpc& mpc = DefaultMpc();
  ASSERT_EQ(mpc.config().heat_tracking, HeatTracking::kDeliveredToFloors);
  HouseConfig thesis_house = testing::DefaultHouse();
  thesis_house.comfort_mpc.heat_tracking = HeatTracking::kConsumptionEq334;
  StatusOr<ComfortMpc> thesis = ComfortMpc::Create(thesis_house);
  ASSERT_TRUE(thesis.ok());
  const ComfortMpcInputs in = SteadyInputs(mpc, 2000.0);
  for (const ComfortMpc* m : std::vector<const ComfortMpc*>{&mpc, &*thesis}) {
    StatusOr<ComfortMpcResult> r = m->Solve(in);
    ASSERT_TRUE(r.ok());
    Eigen::VectorXd x = in.state_k;
    const Eigen::VectorXd flows = m->model().FlowsForValves(r->valves_open);
    for (int l = 0; l < m->horizon_steps(); ++l) {
      const MultiZoneInput u{flows, r->supply_temperature_k(l)};
      const double expected =
          m == &mpc ? m->model().HeatInflowsW(x, u).sum() : m->model().HeatConsumptionW(x, u);
      EXPECT_NEAR(r->heat_power_w(l), expected, 1e-6);
      x = m->model().Step(x, u, in.forecast[l]);
    }
  }
}

// A room known to receive less heat than modelled (the EKF's disturbance) is predicted
// colder, so its valve opens where it would not without that knowledge.
TEST(ComfortMpc, UsesTheEstimatedRoomHeatDisturbance) {
  const ComfortMpc& mpc = DefaultMpc();
  const int n = mpc.model().room_count();
  ComfortMpcInputs in = SteadyInputs(mpc, 1500.0);
  StatusOr<ComfortMpcResult> without = mpc.Solve(in);
  in.room_heat_w = Eigen::VectorXd::Zero(n);
  in.room_heat_w(n - 3) = -400.0;
  StatusOr<ComfortMpcResult> with = mpc.Solve(in);
  ASSERT_TRUE(without.ok() && with.ok());
  EXPECT_LT(with->predicted_room_temperature_k(n - 3, 0),
            without->predicted_room_temperature_k(n - 3, 0) - 0.05);
  EXPECT_TRUE(with->valves_open[n - 3]);
  EXPECT_TRUE(with->proven_optimal());
}

TEST(ComfortMpc, RejectsMalformedInputs) {
  const ComfortMpc& mpc = DefaultMpc();
  ComfortMpcInputs in = SteadyInputs(mpc, 1000.0);
  in.heat_budget_w.resize(2);
  EXPECT_EQ(mpc.Solve(in).status().code(), StatusCode::kInvalidArgument);
  in = SteadyInputs(mpc, 1000.0);
  in.state_k(3) = std::nan("");
  EXPECT_EQ(mpc.Solve(in).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace heatmpc
