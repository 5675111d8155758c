#pragma once
// A small mixed-integer linear programme and its exact solution, for the per-room upper
// layer (core/control/room_plan_mpc.h): best-first branch and bound whose node LPs Clp
// (COIN-OR's simplex, Debian's coinor-libclp) solves. A result with status kOptimal is
// proven: objective - best_bound within the gaps asked for. Columns and rows are built one
// at a time; coefficients are sparse.
//
// Thread-safety: MilpProblem is a plain value. SolveMilp may be called from several
// threads: each call holds one process-wide lock for its solve (a plan per house per hour
// does not need two at once, and COIN-OR's message handlers share statics).

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/common/status.h"

namespace heatmpc {

inline constexpr double kMilpInfinity = std::numeric_limits<double>::infinity();

class MilpProblem {
 public:
  // A column (variable) lower <= x <= upper with cost `objective` per unit; returns its index.
  int AddColumn(double lower, double upper, double objective, bool integer = false);
  // A row lower <= sum_j a_j x_j <= upper; returns its index. Fill it with Set.
  int AddRow(double lower, double upper);
  // Adds `value` to the coefficient of column `column` in row `row`.
  void Add(int row, int column, double value);
  void SetColumnBounds(int column, double lower, double upper);

  int column_count() const { return static_cast<int>(column_lower_.size()); }
  int row_count() const { return static_cast<int>(row_lower_.size()); }
  int integer_count() const;
  // Row activity and objective of a point (for checks).
  double ObjectiveOf(const std::vector<double>& x) const;
  // Largest violation of any bound or row at x (0 when feasible).
  double MaxViolation(const std::vector<double>& x) const;

  const std::vector<double>& column_lower() const { return column_lower_; }
  const std::vector<double>& column_upper() const { return column_upper_; }
  const std::vector<double>& objective() const { return objective_; }
  const std::vector<bool>& integer() const { return integer_; }
  const std::vector<double>& row_lower() const { return row_lower_; }
  const std::vector<double>& row_upper() const { return row_upper_; }
  struct Entry {
    int row, column;
    double value;
  };
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  std::vector<double> column_lower_, column_upper_, objective_;
  std::vector<bool> integer_;
  std::vector<double> row_lower_, row_upper_;
  std::vector<Entry> entries_;
};

struct MilpOptions {
  double time_limit_s = 10.0;
  // The search stops when best - bound <= max(absolute_gap, relative_gap * |best|).
  double absolute_gap = 1e-7;
  double relative_gap = 1e-9;
};

enum class MilpStatus {
  kOptimal,     // proven within the gaps
  kFeasible,    // time limit reached with a solution that is not proven optimal
  kInfeasible,  // proven to have no solution
  kNoSolution,  // time limit reached before any solution was found
};
const char* MilpStatusName(MilpStatus status);

struct MilpResult {
  MilpStatus status = MilpStatus::kNoSolution;
  std::vector<double> values;  // column_count entries when a solution exists
  double objective = 0.0;
  double best_bound = -kMilpInfinity;
  int64_t nodes = 0;
  double solve_time_ms = 0.0;
  bool has_solution() const {
    return status == MilpStatus::kOptimal || status == MilpStatus::kFeasible;
  }
};

// kInvalidArgument for malformed problems (a bound not finite where it must be, lower >
// upper, an entry out of range, a non-finite coefficient); otherwise the solver's result.
StatusOr<MilpResult> SolveMilp(const MilpProblem& problem, const MilpOptions& options = {});

}  // namespace heatmpc
