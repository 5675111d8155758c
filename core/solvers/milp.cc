// SolveMilp: best-first branch and bound over the integer columns with Clp (COIN-OR's
// simplex, through OsiClpSolverInterface) solving every node's LP warm: a dive from the
// basis it stands on, a node taken from the heap from its parent's. It branches by
// pseudo-costs (the bound's mean rise per unit a branching moved each column).
// Cbc's own driver was tried first: on the per-room plan (24 binaries, 1656 columns) it
// re-solved the whole LP from scratch for every incumbent it checked and took 0.4-2.9 s,
// where this takes a few LP re-solves (docs/per-room-plan.md).
#include "core/solvers/milp.h"

#include <CoinMessageHandler.hpp>
#include <CoinPackedMatrix.hpp>
#include <CoinWarmStart.hpp>
#include <OsiClpSolverInterface.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace heatmpc {

int MilpProblem::AddColumn(double lower, double upper, double objective, bool integer) {
  column_lower_.push_back(lower);
  column_upper_.push_back(upper);
  objective_.push_back(objective);
  integer_.push_back(integer);
  return column_count() - 1;
}

int MilpProblem::AddRow(double lower, double upper) {
  row_lower_.push_back(lower);
  row_upper_.push_back(upper);
  return row_count() - 1;
}

void MilpProblem::Add(int row, int column, double value) {
  entries_.push_back({row, column, value});
}

void MilpProblem::SetColumnBounds(int column, double lower, double upper) {
  column_lower_[static_cast<size_t>(column)] = lower;
  column_upper_[static_cast<size_t>(column)] = upper;
}

int MilpProblem::integer_count() const {
  return static_cast<int>(std::count(integer_.begin(), integer_.end(), true));
}

double MilpProblem::ObjectiveOf(const std::vector<double>& x) const {
  double sum = 0.0;
  for (size_t j = 0; j < objective_.size() && j < x.size(); ++j) sum += objective_[j] * x[j];
  return sum;
}

double MilpProblem::MaxViolation(const std::vector<double>& x) const {
  double worst = 0.0;
  for (size_t j = 0; j < x.size() && j < column_lower_.size(); ++j) {
    worst = std::max({worst, column_lower_[j] - x[j], x[j] - column_upper_[j]});
    if (integer_[j]) worst = std::max(worst, std::abs(x[j] - std::round(x[j])));
  }
  std::vector<double> activity(row_lower_.size(), 0.0);
  for (const Entry& e : entries_) {
    activity[static_cast<size_t>(e.row)] += e.value * x[static_cast<size_t>(e.column)];
  }
  for (size_t i = 0; i < activity.size(); ++i) {
    worst = std::max({worst, row_lower_[i] - activity[i], activity[i] - row_upper_[i]});
  }
  return worst;
}

const char* MilpStatusName(MilpStatus status) {
  switch (status) {
    case MilpStatus::kOptimal:
      return "optimal";
    case MilpStatus::kFeasible:
      return "feasible";
    case MilpStatus::kInfeasible:
      return "infeasible";
    case MilpStatus::kNoSolution:
      return "no_solution";
  }
  return "unknown";
}

namespace {

std::mutex& ClpProcessMutex() {
  static std::mutex m;
  return m;
}

Status Check(const MilpProblem& p) {
  const int n = p.column_count();
  for (int j = 0; j < n; ++j) {
    const double lo = p.column_lower()[static_cast<size_t>(j)];
    const double hi = p.column_upper()[static_cast<size_t>(j)];
    if (std::isnan(lo) || std::isnan(hi) || lo > hi || lo == kMilpInfinity ||
        hi == -kMilpInfinity || !std::isfinite(p.objective()[static_cast<size_t>(j)])) {
      return InvalidArgument("column " + std::to_string(j) + ": bounds or cost not valid");
    }
  }
  for (int i = 0; i < p.row_count(); ++i) {
    const double lo = p.row_lower()[static_cast<size_t>(i)];
    const double hi = p.row_upper()[static_cast<size_t>(i)];
    if (std::isnan(lo) || std::isnan(hi) || lo > hi) {
      return InvalidArgument("row " + std::to_string(i) + ": bounds not valid");
    }
  }
  for (const MilpProblem::Entry& e : p.entries()) {
    if (e.row < 0 || e.row >= p.row_count() || e.column < 0 || e.column >= n ||
        !std::isfinite(e.value)) {
      return InvalidArgument("entry (" + std::to_string(e.row) + ", " + std::to_string(e.column) +
                             ") not valid");
    }
  }
  return Status::Ok();
}

}  // namespace

StatusOr<MilpResult> SolveMilp(const MilpProblem& problem, const MilpOptions& options) {
  if (Status s = Check(problem); !s.ok()) return s;
  if (!(options.time_limit_s > 0.0) || !(options.absolute_gap >= 0.0) ||
      !(options.relative_gap >= 0.0)) {
    return InvalidArgument("MilpOptions: time limit must be > 0 and gaps >= 0");
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<int> rows, columns;
  std::vector<double> values;
  rows.reserve(problem.entries().size());
  columns.reserve(problem.entries().size());
  values.reserve(problem.entries().size());
  for (const MilpProblem::Entry& e : problem.entries()) {
    rows.push_back(e.row);
    columns.push_back(e.column);
    values.push_back(e.value);
  }
  const int n = problem.column_count();
  const int m = problem.row_count();
  // Coin's infinity is its own large number.
  auto coin = [](double v) {
    return v == kMilpInfinity ? COIN_DBL_MAX : v == -kMilpInfinity ? -COIN_DBL_MAX : v;
  };
  std::vector<double> col_lo(static_cast<size_t>(n)), col_hi(static_cast<size_t>(n));
  std::vector<double> row_lo(static_cast<size_t>(m)), row_hi(static_cast<size_t>(m));
  for (int j = 0; j < n; ++j) {
    col_lo[static_cast<size_t>(j)] = coin(problem.column_lower()[static_cast<size_t>(j)]);
    col_hi[static_cast<size_t>(j)] = coin(problem.column_upper()[static_cast<size_t>(j)]);
  }
  for (int i = 0; i < m; ++i) {
    row_lo[static_cast<size_t>(i)] = coin(problem.row_lower()[static_cast<size_t>(i)]);
    row_hi[static_cast<size_t>(i)] = coin(problem.row_upper()[static_cast<size_t>(i)]);
  }

  MilpResult result;
  std::lock_guard<std::mutex> lock(ClpProcessMutex());
  OsiClpSolverInterface lp;
  CoinPackedMatrix matrix(true, rows.data(), columns.data(), values.data(),
                          static_cast<CoinBigIndex>(values.size()));
  // A matrix built from triplets has as many rows and columns as the largest index used;
  // empty trailing rows or columns must still exist.
  matrix.setDimensions(m, n);
  lp.loadProblem(matrix, col_lo.data(), col_hi.data(), problem.objective().data(), row_lo.data(),
                 row_hi.data());
  lp.messageHandler()->setLogLevel(0);
  lp.setHintParam(OsiDoReducePrint, true, OsiHintTry);
  lp.initialSolve();
  if (!lp.isProvenOptimal()) {
    result.status =
        lp.isProvenPrimalInfeasible() ? MilpStatus::kInfeasible : MilpStatus::kNoSolution;
    result.solve_time_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return result;
  }

  // Best-first branch and bound over the integer columns, each node's LP re-solved from its
  // parent's basis by the dual simplex (a bound change keeps the basis dual feasible).
  std::vector<int> integer_columns;
  for (int j = 0; j < n; ++j) {
    if (problem.integer()[static_cast<size_t>(j)]) integer_columns.push_back(j);
  }
  // A node keeps its parent's optimal basis: a node taken from the heap after a dive
  // elsewhere starts from it instead of from the far end of that dive (dual feasible after
  // the one bound change that made the node).
  using Basis = std::shared_ptr<const CoinWarmStart>;
  auto basis_now = [&lp]() { return Basis(lp.getWarmStart()); };
  struct Node {
    double bound;
    std::vector<std::pair<int, double>> lower, upper;  // tightened integer bounds
    Basis basis;                                       // the parent's (none: the last one)
    // The branching that made it: which column, up or down, and by how much the parent's
    // value had to move (for the pseudo-costs).
    int branched = -1;
    bool branched_up = false;
    double moved = 0.0;
  };
  // Pseudo-costs: per integer column and direction, the mean rise of the LP value per unit
  // the branching moved the column, over the children solved so far.
  std::vector<double> cost_sum[2], cost_count[2];
  for (auto* v : {&cost_sum[0], &cost_sum[1], &cost_count[0], &cost_count[1]}) {
    v->assign(static_cast<size_t>(n), 0.0);
  }
  auto learn = [&](const Node& node, double rise) {
    if (node.branched < 0 || node.moved <= 0.0) return;
    const int d = node.branched_up ? 1 : 0;
    cost_sum[d][static_cast<size_t>(node.branched)] += std::max(0.0, rise) / node.moved;
    cost_count[d][static_cast<size_t>(node.branched)] += 1.0;
  };
  auto worse = [](const Node& x, const Node& y) { return x.bound > y.bound; };
  std::vector<Node> open;
  auto apply = [&](const Node& node) {
    for (int j : integer_columns) {
      lp.setColBounds(j, col_lo[static_cast<size_t>(j)], col_hi[static_cast<size_t>(j)]);
    }
    for (const auto& [j, v] : node.lower) lp.setColLower(j, v);
    for (const auto& [j, v] : node.upper) lp.setColUpper(j, v);
  };
  double incumbent = kMilpInfinity;
  std::vector<double> best;
  auto gap_closed = [&](double bound) {
    return incumbent - bound <=
           std::max(options.absolute_gap, options.relative_gap * std::abs(incumbent));
  };
  // Rounds the node's LP solution and solves the rest: a feasible incumbent when it works.
  // The node's basis is put back afterwards, so the dive goes on from where it was.
  auto try_rounding = [&](const Node& node, const double* x) {
    const Basis before = basis_now();
    Node fixed = node;
    for (int j : integer_columns) {
      const double v = std::round(x[j]);
      fixed.lower.emplace_back(j, v);
      fixed.upper.emplace_back(j, v);
    }
    apply(fixed);
    lp.resolve();
    if (lp.isProvenOptimal() && lp.getObjValue() < incumbent) {
      incumbent = lp.getObjValue();
      best.assign(lp.getColSolution(), lp.getColSolution() + n);
    }
    if (before) lp.setWarmStart(before.get());
  };
  open.push_back(Node{lp.getObjValue(), {}, {}, nullptr});
  double best_open_bound = lp.getObjValue();
  bool stopped = false;
  // Each branching dives into the child on the side the LP value rounds to (depth first,
  // near the parent's basis, finding incumbents early); the other child waits in the heap,
  // and when a dive ends the node with the best bound is taken next.
  std::optional<Node> dive;
  while (dive || !open.empty()) {
    Node node;
    const bool diving = dive.has_value();
    if (diving) {
      node = std::move(*dive);
      dive.reset();
    } else {
      std::pop_heap(open.begin(), open.end(), worse);
      node = std::move(open.back());
      open.pop_back();
      best_open_bound = node.bound;
    }
    if (!best.empty() && gap_closed(node.bound)) {
      if (diving) continue;
      open.clear();  // the best bound left cannot beat the incumbent: proven
      break;
    }
    const double elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed_s > options.time_limit_s) {
      open.push_back(std::move(node));
      stopped = true;
      break;
    }
    apply(node);
    if (!diving && node.basis) lp.setWarmStart(node.basis.get());
    lp.resolve();
    ++result.nodes;
    if (!lp.isProvenOptimal()) continue;  // infeasible subtree
    const double value = lp.getObjValue();
    learn(node, value - node.bound);
    if (!best.empty() && gap_closed(value)) continue;
    const double* x = lp.getColSolution();
    // Branch on the fractional column whose children are expected to raise the bound most
    // (the product of the two pseudo-costs times the distances; a direction not yet
    // tried counts as the mean of those tried), the most fractional one until any is
    // known. The first fractional column in column order needed up to twice the nodes of
    // the most fractional one on the per-room plan; what pseudo-costs add alone was not
    // measured apart from the other solver changes (docs/solvers.md gives them together).
    double mean_cost[2] = {0.0, 0.0};
    for (int d = 0; d < 2; ++d) {
      double sum = 0.0, count = 0.0;
      for (int j : integer_columns) {
        if (cost_count[d][static_cast<size_t>(j)] > 0.0) {
          sum += cost_sum[d][static_cast<size_t>(j)] / cost_count[d][static_cast<size_t>(j)];
          count += 1.0;
        }
      }
      mean_cost[d] = count > 0.0 ? sum / count : 1.0;
    }
    int branch = -1;
    double best_score = -1.0;
    for (int j : integer_columns) {
      const double f = x[j] - std::floor(x[j]);
      if (std::min(f, 1.0 - f) <= 1e-6) continue;
      double c[2];
      for (int d = 0; d < 2; ++d) {
        const size_t k = static_cast<size_t>(j);
        c[d] = cost_count[d][k] > 0.0 ? cost_sum[d][k] / cost_count[d][k] : mean_cost[d];
      }
      const double score = std::max(f * c[0], 1e-6) * std::max((1.0 - f) * c[1], 1e-6);
      if (score > best_score) {
        best_score = score;
        branch = j;
      }
    }
    if (branch < 0) {
      if (value < incumbent) {
        incumbent = value;
        best.assign(x, x + n);
      }
      continue;
    }
    const double v = x[branch];
    if (best.empty() || result.nodes % 16 == 1) {
      std::vector<double> copy(x, x + n);
      try_rounding(node, copy.data());
    }
    const bool up_first = v - std::floor(v) >= 0.5;
    Node down = node, up = node;
    down.bound = up.bound = value;
    // Only the child left in the heap needs the basis: the dive starts from the LP as it is.
    (up_first ? down : up).basis = basis_now();
    down.upper.emplace_back(branch, std::floor(v));
    up.lower.emplace_back(branch, std::ceil(v));
    down.branched = up.branched = branch;
    up.branched_up = true;
    down.moved = v - std::floor(v);
    up.moved = std::ceil(v) - v;
    dive = up_first ? std::move(up) : std::move(down);
    open.push_back(up_first ? std::move(down) : std::move(up));
    std::push_heap(open.begin(), open.end(), worse);
  }
  if (!best.empty()) {
    result.values = std::move(best);
    for (int j : integer_columns) {
      result.values[static_cast<size_t>(j)] = std::round(result.values[static_cast<size_t>(j)]);
    }
    result.objective = problem.ObjectiveOf(result.values);
    double bound = incumbent;
    for (const Node& node : open) bound = std::min(bound, node.bound);
    if (dive) bound = std::min(bound, dive->bound);
    if (stopped) bound = std::min(bound, best_open_bound);
    result.best_bound = std::min(bound, result.objective);
    result.status = stopped ? MilpStatus::kFeasible : MilpStatus::kOptimal;
  } else {
    result.status = stopped ? MilpStatus::kNoSolution : MilpStatus::kInfeasible;
  }
  result.solve_time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace heatmpc
