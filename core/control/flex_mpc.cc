#include "core/control/flex_mpc.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <vector>

#include "core/control/internal/flex_problem.h"
#include "core/control/internal/flex_relaxation.h"
#include "core/model/multizone_model.h"

namespace heatmpc {

StatusOr<FlexMpc> FlexMpc::Create(const HouseConfig& house) {
  if (FieldProblems problems = ValidateHouse(house); !problems.empty()) {
    return InvalidArgument(JoinProblems(problems));
  }
  StatusOr<SingleZoneModel> model =
      SingleZoneModel::Create(house.single_zone, house.flex_mpc.sample_time_s);
  if (!model.ok()) return model.status();
  return FlexMpc(house, std::move(model).value());
}

namespace {

using Schedule = std::vector<int8_t>;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
// A relaxed delta this close to 0 or 1 counts as integral.
constexpr double kIntegralityTolerance = 1e-6;

struct Node {
  Schedule fixed;  // -1 free, 0 off, 1 on
  double bound = -kInfinity;
  int depth = 0;
};
struct NodeOrder {
  // Lowest bound first; among equal bounds the deepest, so ties dive towards leaves.
  bool operator()(const Node& a, const Node& b) const {
    if (a.bound != b.bound) return a.bound > b.bound;
    return a.depth < b.depth;
  }
};

// The branch-and-bound search of one Solve.
class Search {
 public:
  Search(const FlexProblem& problem, const SingleZoneModel& model, const FlexMpcInput& input,
         const FlexSwitchingRules& rules, double gap_dkk)
      : p_(problem), model_(model), input_(input), rules_(rules), gap_(gap_dkk) {}

  // Solves the convex problem of a complete schedule (once per schedule) and keeps the
  // exactly evaluated plan if it is the best so far. Returns the schedule's optimal cost.
  double TrySchedule(const Schedule& schedule) {
    if (auto it = tried_.find(schedule); it != tried_.end()) return it->second;
    FlexRelaxationResult relaxed = SolveFlexRelaxation(p_, schedule);
    ++convex_solves_;
    if (!relaxed.converged) ++unconverged_leaves_;
    FlexMpcResult plan = EvaluateFlexPlan(p_, model_, input_, schedule, relaxed.heat_kw);
    tried_[schedule] = plan.objective_dkk;
    if (plan.objective_dkk < best_cost_) {
      best_cost_ = plan.objective_dkk;
      best_ = std::move(plan);
    }
    return tried_[schedule];
  }

  // Processes one node: propagate the switching rules, bound, prune or branch.
  void Process(Node node) {
    std::vector<std::array<bool, 2>> feasible;
    if (!rules_.Propagate(node.fixed, &feasible)) return;  // no schedule left: infeasible
    int free_count = 0;
    for (size_t j = 0; j < node.fixed.size(); ++j) {
      if (node.fixed[j] >= 0) continue;
      if (feasible[j][0] != feasible[j][1]) {
        node.fixed[j] = feasible[j][1] ? 1 : 0;
      } else {
        ++free_count;
      }
    }
    if (free_count == 0) {
      Close(TrySchedule(node.fixed));
      return;
    }
    FlexRelaxationResult relaxed = SolveFlexRelaxation(p_, node.fixed);
    ++nodes_;
    ++convex_solves_;
    // The relaxation bounds the convex part; the starts every completion of the fixed steps
    // has add their cost to it (a sum of lower bounds).
    if (relaxed.converged) {
      node.bound = std::max(node.bound, relaxed.lower_bound_dkk + p_.StartCostDkk(node.fixed));
    }
    if (node.bound >= best_cost_ - gap_) {
      Close(node.bound);
      return;
    }
    // Incumbent heuristic: the feasible schedule nearest to the relaxed delta.
    std::vector<double> target(relaxed.delta.data(), relaxed.delta.data() + relaxed.delta.size());
    Schedule nearest;
    if (rules_.Closest(node.fixed, target, &nearest)) TrySchedule(nearest);
    if (node.bound >= best_cost_ - gap_) {
      Close(node.bound);
      return;
    }
    // Branch on the most fractional free delta; if all are integral (the relaxation ignores
    // the switching rules on free steps), on the first step where the nearest feasible
    // schedule disagrees with it.
    int branch = -1;
    double most = kIntegralityTolerance;
    for (size_t j = 0; j < node.fixed.size(); ++j) {
      if (node.fixed[j] >= 0) continue;
      const double fractionality = std::min(relaxed.delta(j), 1.0 - relaxed.delta(j));
      if (fractionality > most) {
        most = fractionality;
        branch = static_cast<int>(j);
      }
    }
    for (size_t j = 0; branch < 0 && j < node.fixed.size(); ++j) {
      if (node.fixed[j] < 0 && !nearest.empty() &&
          nearest[j] != static_cast<int8_t>(std::lround(relaxed.delta(j)))) {
        branch = static_cast<int>(j);
      }
    }
    for (size_t j = 0; branch < 0 && j < node.fixed.size(); ++j) {
      if (node.fixed[j] < 0) branch = static_cast<int>(j);
    }
    // Visit first the child the relaxation leans to (it wins ties in the queue by order).
    const int first = relaxed.delta(branch) >= 0.5 ? 1 : 0;
    for (int v : {first, 1 - first}) {
      Node child{node.fixed, node.bound, node.depth + 1};
      child.fixed[branch] = static_cast<int8_t>(v);
      queue_.push(std::move(child));
    }
  }

  void Run(const Schedule& root, std::chrono::steady_clock::time_point deadline) {
    queue_.push(Node{root, -kInfinity, 0});
    while (!queue_.empty()) {
      if (std::chrono::steady_clock::now() >= deadline) {
        timed_out_ = true;
        break;
      }
      Node node = queue_.top();
      queue_.pop();
      if (node.bound >= best_cost_ - gap_) {
        Close(node.bound);
        continue;
      }
      Process(std::move(node));
    }
  }

  double LowerBound() const {
    double bound = std::min(closed_bound_, best_cost_);
    if (!queue_.empty()) bound = std::min(bound, queue_.top().bound);
    return bound;
  }
  bool proven() const { return queue_.empty() && !timed_out_ && unconverged_leaves_ == 0; }
  bool timed_out() const { return timed_out_; }
  int unconverged_leaves() const { return unconverged_leaves_; }
  bool has_plan() const { return best_cost_ < kInfinity; }
  FlexMpcResult& best() { return best_; }
  int nodes() const { return nodes_; }
  int convex_solves() const { return convex_solves_; }

 private:
  void Close(double bound) { closed_bound_ = std::min(closed_bound_, bound); }

  const FlexProblem& p_;
  const SingleZoneModel& model_;
  const FlexMpcInput& input_;
  const FlexSwitchingRules& rules_;
  const double gap_;
  std::priority_queue<Node, std::vector<Node>, NodeOrder> queue_;
  std::map<Schedule, double> tried_;
  FlexMpcResult best_;
  double best_cost_ = kInfinity;
  double closed_bound_ = kInfinity;
  int nodes_ = 0, convex_solves_ = 0, unconverged_leaves_ = 0;
  bool timed_out_ = false;
};

}  // namespace

StatusOr<FlexMpcResult> FlexMpc::Solve(const FlexMpcInput& input,
                                       const FlexMpcSolveOptions& options) const {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  StatusOr<FlexProblem> problem = BuildFlexProblem(house_, model_, input);
  if (!problem.ok()) return problem.status();
  const FlexSwitchingRules rules(problem->min_on_steps, problem->min_off_steps,
                                 input.heat_pump_on_history);
  const double budget_ms =
      options.time_budget_ms > 0.0 ? options.time_budget_ms : house_.flex_mpc.time_budget_ms;
  const Clock::time_point deadline =
      start + std::chrono::microseconds(static_cast<int64_t>(budget_ms * 1000.0));

  Schedule root(problem->horizon, -1);
  for (size_t j = 0; j < input.heat_pump_on_decided.size() && j < root.size(); ++j) {
    root[j] = input.heat_pump_on_decided[j] ? 1 : 0;
  }
  // Locked steps (and caps below P_e,min) are fixed off at the root: never branched on,
  // and the propagation counts them as off time for the minimum off-time.
  bool any_forced_off = false;
  for (int j = 0; j < problem->horizon; ++j) {
    if (!problem->hours[j].forced_off) continue;
    root[j] = 0;
    any_forced_off = true;
  }
  if (std::vector<std::array<bool, 2>> feasible; !rules.Propagate(root, &feasible)) {
    return InvalidArgument(
        any_forced_off
            ? "heat_pump_locked: no schedule respects the minimum on- and off-times with these "
              "locked steps, decided steps and heat_pump_on_history (a lock cuts a run in "
              "progress only through CutSwitchingHistoryAtLock)"
            : "heat_pump_on_decided: no schedule respects the minimum on- and off-times with "
              "these decided steps and heat_pump_on_history");
  }
  Search search(*problem, model_, input, rules, house_.flex_mpc.optimality_gap_dkk);
  search.Run(root, deadline);
  if (!search.has_plan()) {
    // Out of time before any schedule was solved: the feasible schedule with the heat pump
    // off wherever the rules allow, at minimum heat where they force it on. Needs no solve.
    Schedule off;
    rules.Closest(root, std::vector<double>(problem->horizon, 0.0), &off);
    Eigen::VectorXd heat = Eigen::VectorXd::Zero(problem->horizon);
    for (int j = 0; j < problem->horizon; ++j) {
      if (off[j] == 1) heat(j) = problem->hours[j].heat_min_kw;
    }
    search.best() = EvaluateFlexPlan(*problem, model_, input, off, heat);
  }
  FlexMpcResult result = std::move(search.best());
  const FlexBaseline baseline = EstimateSteadyThermostat(*problem, house_, input);
  result.baseline_energy_kwh = baseline.energy_kwh;
  result.baseline_cost_dkk = baseline.cost_dkk;
  result.outcome = search.timed_out()                ? SolveOutcome::kBudgetReached
                   : search.unconverged_leaves() > 0 ? SolveOutcome::kNotConverged
                   : search.proven()                 ? SolveOutcome::kOptimal
                                                     : SolveOutcome::kBudgetReached;
  result.lower_bound_dkk = std::min(search.LowerBound(), result.objective_dkk);
  result.nodes = search.nodes();
  result.convex_solves = search.convex_solves();
  result.solve_time_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  return result;
}

}  // namespace heatmpc
