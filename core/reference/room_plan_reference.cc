#include "core/reference/room_plan_reference.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "core/solvers/ipopt_qp.h"

namespace heatmpc {
namespace {

// The MILP with its on/off columns fixed at `schedule`, as Ipopt's QP with H = 0: rows with
// equal bounds are equalities, the others one or two inequalities.
StatusOr<double> SolveFixed(const MilpProblem& milp, const std::vector<int>& on_columns,
                            const std::vector<int8_t>& schedule) {
  const int n = milp.column_count();
  IpoptQp qp;
  qp.hessian = Eigen::MatrixXd::Zero(n, n);
  qp.gradient = Eigen::Map<const Eigen::VectorXd>(milp.objective().data(), n);
  qp.lower = Eigen::Map<const Eigen::VectorXd>(milp.column_lower().data(), n);
  qp.upper = Eigen::Map<const Eigen::VectorXd>(milp.column_upper().data(), n);
  for (size_t j = 0; j < on_columns.size(); ++j) {
    const double v = schedule[j];
    if (v < qp.lower(on_columns[j]) || v > qp.upper(on_columns[j])) {
      return FailedPrecondition("schedule fixes a step the problem fixes otherwise");
    }
    qp.lower(on_columns[j]) = qp.upper(on_columns[j]) = v;
  }
  Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(milp.row_count(), n);
  for (const MilpProblem::Entry& e : milp.entries()) rows(e.row, e.column) += e.value;
  std::vector<int> eq, le, ge;
  for (int i = 0; i < milp.row_count(); ++i) {
    const double lo = milp.row_lower()[static_cast<size_t>(i)];
    const double hi = milp.row_upper()[static_cast<size_t>(i)];
    if (lo == hi) {
      eq.push_back(i);
      continue;
    }
    if (std::isfinite(hi)) le.push_back(i);
    if (std::isfinite(lo)) ge.push_back(i);
  }
  qp.equality.resize(static_cast<int>(eq.size()), n);
  qp.equality_rhs.resize(static_cast<int>(eq.size()));
  for (size_t k = 0; k < eq.size(); ++k) {
    qp.equality.row(static_cast<int>(k)) = rows.row(eq[k]);
    qp.equality_rhs(static_cast<int>(k)) = milp.row_lower()[static_cast<size_t>(eq[k])];
  }
  qp.inequality.resize(static_cast<int>(le.size() + ge.size()), n);
  qp.inequality_bound.resize(static_cast<int>(le.size() + ge.size()));
  int k = 0;
  for (int i : le) {
    qp.inequality.row(k) = rows.row(i);
    qp.inequality_bound(k++) = milp.row_upper()[static_cast<size_t>(i)];
  }
  for (int i : ge) {
    qp.inequality.row(k) = -rows.row(i);
    qp.inequality_bound(k++) = -milp.row_lower()[static_cast<size_t>(i)];
  }
  StatusOr<IpoptQpResult> r =
      SolveQpWithIpopt(qp, Eigen::VectorXd::Zero(n), {.tolerance = 1e-9, .max_iterations = 3000});
  if (!r.ok()) return r.status();
  return r->objective;
}

}  // namespace

StatusOr<RoomPlanReferenceResult> SolveRoomPlanByEnumeration(const RoomPlanMpc& mpc,
                                                             const RoomPlanInput& input) {
  const auto start = std::chrono::steady_clock::now();
  const HouseConfig& house = mpc.house();
  const int h = house.flex_mpc.horizon_steps;
  if (h > 12) return InvalidArgument("horizon_steps: enumeration needs 12 or fewer");
  StatusOr<RoomPlanMpc::Built> built = mpc.Build(input);
  if (!built.ok()) return built.status();
  RoomPlanReferenceResult result;
  result.objective_dkk = std::numeric_limits<double>::infinity();
  for (int pattern = 0; pattern < (1 << h); ++pattern) {
    std::vector<int8_t> schedule(static_cast<size_t>(h));
    for (int j = 0; j < h; ++j) schedule[static_cast<size_t>(j)] = (pattern >> j) & 1;
    if (!built->schedule_allowed(schedule)) continue;
    StatusOr<double> value = SolveFixed(built->milp, built->on_column, schedule);
    if (!value.ok()) continue;  // fixed otherwise, or infeasible for this schedule
    ++result.schedules_solved;
    if (*value < result.objective_dkk) {
      result.objective_dkk = *value;
      result.schedule = schedule;
    }
  }
  if (result.schedules_solved == 0) return FailedPrecondition("no schedule could be solved");
  result.solve_time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace heatmpc
