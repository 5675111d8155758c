// The per-room upper layer as a MILP (room_plan_mpc.h has the formulation).
#include "core/control/room_plan_mpc.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/common/units.h"
#include "core/control/internal/flex_problem.h"

namespace heatmpc {

namespace {

// Chords of the heat-pump curve between P_e,min and the step's P_e,max: 8 segments keep
// the interpolant within about 0.1 % of the curve for the thesis's pump (it is close to
// linear), and each costs one row per step.
constexpr int kCurveSegments = 8;

constexpr double kTerminalHours = 6.0;

bool AllFinite(const Eigen::MatrixXd& m) { return m.allFinite(); }

}  // namespace

struct RoomPlanMpc::Layout {
  int rooms = 0, horizon = 0;
  std::vector<int> on, electric, grid, start;       // per step
  std::vector<std::vector<int>> heat;               // [j][i], kW
  std::vector<std::vector<int>> state;              // [j][s], x_{j+1}, K
  std::vector<std::vector<int>> below, cold, warm;  // [j][i], K
  double offset_k = 0.0;                            // T0: the state columns hold T - T0
  FlexProblem problem;
};

StatusOr<RoomPlanMpc> RoomPlanMpc::Create(const HouseConfig& house) {
  if (FieldProblems problems = ValidateHouse(house); !problems.empty()) {
    return InvalidArgument(JoinProblems(problems));
  }
  StatusOr<MultiZoneModel> model = MultiZoneModel::Create(house, house.flex_mpc.sample_time_s);
  if (!model.ok()) return model.status();
  StatusOr<SingleZoneModel> single =
      SingleZoneModel::Create(house.single_zone, house.flex_mpc.sample_time_s);
  if (!single.ok()) return single.status();
  return RoomPlanMpc(house, std::move(model).value(), std::move(single).value());
}

StatusOr<RoomPlanMpc::Built> RoomPlanMpc::Build(const RoomPlanInput& input) const {
  Layout layout;
  return BuildWithLayout(input, &layout);
}

StatusOr<RoomPlanMpc::Built> RoomPlanMpc::BuildWithLayout(const RoomPlanInput& input,
                                                          Layout* L) const {
  StatusOr<FlexProblem> fp = BuildFlexProblem(house_, single_zone_, input.flex);
  if (!fp.ok()) return fp.status();
  const int n = model_.room_count();
  const int H = fp->horizon;
  const int ns = 2 * n;
  if (input.multizone_state_k.size() != ns || !AllFinite(input.multizone_state_k)) {
    return InvalidArgument("multizone_state_k: expected " + std::to_string(ns) +
                           " finite temperatures");
  }
  if (input.room_reference_k.rows() != n || input.room_reference_k.cols() != H ||
      !AllFinite(input.room_reference_k)) {
    return InvalidArgument("room_reference_k: expected " + std::to_string(n) + " x " +
                           std::to_string(H) + " finite references");
  }
  if (input.room_heat_w.size() != 0 &&
      (input.room_heat_w.size() != n || !AllFinite(input.room_heat_w))) {
    return InvalidArgument("room_heat_w: expected none or " + std::to_string(n) + " values");
  }
  if (input.room_gains_w.size() != 0 &&
      (input.room_gains_w.rows() != n || input.room_gains_w.cols() != H ||
       !AllFinite(input.room_gains_w))) {
    return InvalidArgument("room_gains_w: expected none or " + std::to_string(n) + " x " +
                           std::to_string(H) + " values");
  }
  const FlexMpcConfig& cfg = house_.flex_mpc;
  const double dt_h = fp->step_h;
  const double band_cold_k = house_.comfort.band_cold_k;
  const double band_warm_k = house_.comfort.band_warm_k;
  const double supply_max_k = KelvinFromCelsius(house_.heat_pump.supply_temperature_max_c);
  // k_i = c qbar_i b_i, kW per K: what an open circuit delivers per kelvin of supply above
  // its floor (eq. 3.17).
  const Eigen::VectorXd k_kw_per_k =
      model_.water_specific_heat_j_per_kg_k() *
      model_.nominal_flow_kg_per_s().cwiseProduct(model_.floor_bias()) / 1000.0;
  const Eigen::MatrixXd& A = model_.a_d();
  const Eigen::MatrixXd B_kw = model_.b_d() * 1000.0;  // K per kW held one step
  const Eigen::MatrixXd& E = model_.e_d();
  const Eigen::MatrixXd& G = model_.g_d();  // K per W into the air held one step

  L->rooms = n;
  L->offset_k = input.room_reference_k.mean();
  L->horizon = H;
  L->on.assign(H, -1);
  L->electric.assign(H, -1);
  L->grid.assign(H, -1);
  L->start.assign(H, -1);
  L->heat.assign(H, std::vector<int>(n, -1));
  L->state.assign(H, std::vector<int>(ns, -1));
  L->below.assign(H, std::vector<int>(n, -1));
  L->cold.assign(H, std::vector<int>(n, -1));
  L->warm.assign(H, std::vector<int>(n, -1));

  // Which on/off values the switching rules (with history and decided steps) leave open at
  // each step; a value no feasible schedule has is fixed here, the rest is rows below.
  FlexSwitchingRules rules(fp->min_on_steps, fp->min_off_steps, input.flex.heat_pump_on_history);
  std::vector<int8_t> fixed(static_cast<size_t>(H), -1);
  for (int j = 0; j < H; ++j) {
    if (fp->hours[j].forced_off) fixed[j] = 0;
    if (j < static_cast<int>(input.flex.heat_pump_on_decided.size())) {
      const int8_t d = input.flex.heat_pump_on_decided[j] ? 1 : 0;
      if (fixed[j] == 0 && d == 1) {
        return InvalidArgument("heat_pump_on_decided: step " + std::to_string(j) +
                               " is forced off by a grid limit");
      }
      fixed[j] = d;
    }
  }
  std::vector<std::array<bool, 2>> feasible;
  if (!rules.Propagate(fixed, &feasible)) {
    return InvalidArgument(
        "heat_pump_on_decided: no schedule meets the switching rules and the grid limits");
  }

  Built built;
  MilpProblem& p = built.milp;
  const double on_before = fp->on_before_horizon ? 1.0 : 0.0;  // delta_{-1}
  for (int j = 0; j < H; ++j) {
    const FlexHourData& hd = fp->hours[j];
    const double lo = feasible[j][0] ? 0.0 : 1.0, hi = feasible[j][1] ? 1.0 : 0.0;
    L->on[j] = p.AddColumn(lo, hi, 0.0, true);
    L->electric[j] =
        p.AddColumn(0.0, std::max(0.0, hd.electric_max_kw), hd.electric_cost_dkk_per_kw);
    L->grid[j] = p.AddColumn(0.0, kMilpInfinity, hd.grid_cost_dkk_per_kw);
    if (fp->start_cost_dkk > 0.0) L->start[j] = p.AddColumn(0.0, 1.0, fp->start_cost_dkk);
    for (int i = 0; i < n; ++i) {
      // At step 0 the floor is known: the circuit's limit is a bound.
      const double first_max_kw =
          j == 0 ? std::max(0.0, k_kw_per_k(i) * (supply_max_k - input.multizone_state_k(i)))
                 : kMilpInfinity;
      L->heat[j][i] = p.AddColumn(0.0, first_max_kw, 0.0);
    }
    for (int s = 0; s < ns; ++s) L->state[j][s] = p.AddColumn(-kMilpInfinity, kMilpInfinity, 0.0);
    for (int i = 0; i < n; ++i) {
      // A room left below its reference at the end of the horizon stays there after it
      // (the plan's soft terminal constraint, as eq. 9.39 for the mean): weighed as
      // kTerminalHours of it, so the plan does not coast out of its last hours.
      const double hours = j == H - 1 ? dt_h * kTerminalHours : dt_h;
      L->below[j][i] =
          p.AddColumn(0.0, kMilpInfinity, cfg.room_below_reference_dkk_per_k_h * hours);
      L->cold[j][i] = p.AddColumn(0.0, kMilpInfinity, cfg.room_cold_dkk_per_k_h * hours);
      L->warm[j][i] = p.AddColumn(0.0, kMilpInfinity, cfg.room_warm_dkk_per_k_h * dt_h);
    }
  }

  Eigen::VectorXd air_w = Eigen::VectorXd::Zero(n);
  if (input.room_heat_w.size() == n) air_w = input.room_heat_w;
  for (int j = 0; j < H; ++j) {
    const FlexHourData& hd = fp->hours[j];
    // Dynamics: x_{j+1} - A x_j - B P_j = E d_j + G (w + g_j), x_0 known (eq. 3.23).
    const Eigen::Vector2d d(input.flex.solar_intensity[j], input.flex.ambient_temperature_k[j]);
    Eigen::VectorXd into_air_w = air_w;
    if (input.room_gains_w.size() != 0) into_air_w += input.room_gains_w.col(j);
    Eigen::VectorXd rhs = E * d + G * into_air_w;
    // The state columns hold T - T0 (T0 the mean reference), a few kelvin rather than 294.
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(ns);
    if (j == 0) {
      rhs += A * input.multizone_state_k - ones * L->offset_k;
    } else {
      rhs += (A * ones - ones) * L->offset_k;
    }
    for (int s = 0; s < ns; ++s) {
      const int row = p.AddRow(rhs(s), rhs(s));
      p.Add(row, L->state[j][s], 1.0);
      if (j > 0) {
        for (int t = 0; t < ns; ++t) {
          if (A(s, t) != 0.0) p.Add(row, L->state[j - 1][t], -A(s, t));
        }
      }
      for (int i = 0; i < n; ++i) {
        if (B_kw(s, i) != 0.0) p.Add(row, L->heat[j][i], -B_kw(s, i));
      }
    }
    // Each circuit at most what it delivers open at the highest supply (eq. 3.17), from the
    // floor temperature at the start of the step.
    if (j > 0) {
      for (int i = 0; i < n; ++i) {
        const int row = p.AddRow(-kMilpInfinity, k_kw_per_k(i) * (supply_max_k - L->offset_k));
        p.Add(row, L->heat[j][i], 1.0);
        p.Add(row, L->state[j - 1][i], k_kw_per_k(i));
      }
    }
    // The compressor's least output while on; nothing while off (eq. 4.18-4.19).
    {
      const int row = p.AddRow(0.0, kMilpInfinity);
      for (int i = 0; i < n; ++i) p.Add(row, L->heat[j][i], 1.0);
      p.Add(row, L->on[j], -hd.heat_min_kw);
    }
    // Heat at most the curve's chords (concave curve: the interpolant lies below it).
    const double e_lo = fp->electric_min_kw, e_hi = std::max(hd.electric_max_kw, e_lo);
    for (int k = 0; k < kCurveSegments; ++k) {
      const double e0 = e_lo + (e_hi - e_lo) * k / kCurveSegments;
      const double e1 = e_lo + (e_hi - e_lo) * (k + 1) / kCurveSegments;
      const double f0 = fp->CurveKw(j, e0, 1.0), f1 = fp->CurveKw(j, e1, 1.0);
      const double slope = e1 > e0 ? (f1 - f0) / (e1 - e0) : 0.0;
      // sum P - (f0 - slope e0) delta - slope P_e <= 0
      const int row = p.AddRow(-kMilpInfinity, 0.0);
      for (int i = 0; i < n; ++i) p.Add(row, L->heat[j][i], 1.0);
      p.Add(row, L->on[j], -(f0 - slope * e0));
      p.Add(row, L->electric[j], -slope);
      if (e1 <= e0) break;
    }
    {
      const int lo_row = p.AddRow(0.0, kMilpInfinity);  // P_e >= P_e,min delta
      p.Add(lo_row, L->electric[j], 1.0);
      p.Add(lo_row, L->on[j], -fp->electric_min_kw);
      const int hi_row = p.AddRow(-kMilpInfinity, 0.0);  // P_e <= P_e,max delta
      p.Add(hi_row, L->electric[j], 1.0);
      p.Add(hi_row, L->on[j], -std::max(0.0, hd.electric_max_kw));
      const int grid_row = p.AddRow(-hd.pv_kw, kMilpInfinity);  // P_grid >= P_e - P_pv
      p.Add(grid_row, L->grid[j], 1.0);
      p.Add(grid_row, L->electric[j], -1.0);
    }
    // Comfort of every room at the end of the step.
    for (int i = 0; i < n; ++i) {
      const double r = input.room_reference_k(i, j) - L->offset_k;
      const int t_col = L->state[j][n + i];
      const int below_row = p.AddRow(r, kMilpInfinity);
      p.Add(below_row, t_col, 1.0);
      p.Add(below_row, L->below[j][i], 1.0);
      const int cold_row = p.AddRow(r - band_cold_k, kMilpInfinity);
      p.Add(cold_row, t_col, 1.0);
      p.Add(cold_row, L->cold[j][i], 1.0);
      const int warm_row = p.AddRow(-kMilpInfinity, r + band_warm_k);
      p.Add(warm_row, t_col, 1.0);
      p.Add(warm_row, L->warm[j][i], -1.0);
    }
    // Starts: s_j >= delta_j - delta_{j-1}.
    if (L->start[j] >= 0) {
      const double before = j == 0 ? on_before : 0.0;
      const int row = p.AddRow(-before, kMilpInfinity);
      p.Add(row, L->start[j], 1.0);
      p.Add(row, L->on[j], -1.0);
      if (j > 0) p.Add(row, L->on[j - 1], 1.0);
    }
  }
  // Minimum on- and off-times inside the horizon (eqs. 9.24-9.25), in the start/stop form
  // of Rajan and Takriti (2005): with v_j, w_j >= 0 and delta_j - delta_{j-1} = v_j - w_j,
  //   sum_{k=j-min_on+1..j} v_k <= delta_j,   sum_{k=j-min_off+1..j} w_k <= 1 - delta_j.
  // For on/off values that are whole it says what the pairwise rows delta_t >= delta_j -
  // delta_{j-1} (t < j + min_on) say, and its relaxation is the convex hull of the allowed
  // schedules, so fractional on/off values that no schedule averages are cut off before
  // any branching (its effect alone on the node counts was not measured: docs/solvers.md
  // gives the three solver changes together). The history's own constraints on the
  // leading steps are the fixings above; sums start at step 0.
  if (fp->min_on_steps > 1 || fp->min_off_steps > 1) {
    std::vector<int> up(static_cast<size_t>(H)), down(static_cast<size_t>(H));
    for (int j = 0; j < H; ++j) {
      up[j] = p.AddColumn(0.0, 1.0, 0.0);
      down[j] = p.AddColumn(0.0, 1.0, 0.0);
      const double before = j == 0 ? on_before : 0.0;
      const int row = p.AddRow(before, before);  // d_j - v_j + w_j = d_{j-1}
      p.Add(row, L->on[j], 1.0);
      if (j > 0) p.Add(row, L->on[j - 1], -1.0);
      p.Add(row, up[j], -1.0);
      p.Add(row, down[j], 1.0);
    }
    for (int j = 0; j < H; ++j) {
      if (fp->min_on_steps > 1) {
        const int row = p.AddRow(-kMilpInfinity, 0.0);  // sum v_k - d_j <= 0
        for (int k = std::max(0, j - fp->min_on_steps + 1); k <= j; ++k) p.Add(row, up[k], 1.0);
        p.Add(row, L->on[j], -1.0);
      }
      if (fp->min_off_steps > 1) {
        const int row = p.AddRow(-kMilpInfinity, 1.0);  // sum w_k + d_j <= 1
        for (int k = std::max(0, j - fp->min_off_steps + 1); k <= j; ++k) {
          p.Add(row, down[k], 1.0);
        }
        p.Add(row, L->on[j], 1.0);
      }
    }
  }
  built.on_column = L->on;
  built.schedule_allowed = [rules](const std::vector<int8_t>& schedule) {
    return rules.IsFeasible(schedule);
  };
  L->problem = std::move(fp).value();
  return built;
}

StatusOr<RoomPlanResult> RoomPlanMpc::Solve(const RoomPlanInput& input,
                                            const FlexMpcSolveOptions& options) const {
  Layout L;
  StatusOr<Built> built = BuildWithLayout(input, &L);
  if (!built.ok()) return built.status();
  const FlexProblem& fp = L.problem;
  MilpOptions mo;
  const double budget_ms =
      options.time_budget_ms > 0.0 ? options.time_budget_ms : house_.flex_mpc.time_budget_ms;
  mo.time_limit_s = std::max(1e-3, budget_ms / 1000.0);
  mo.absolute_gap = house_.flex_mpc.optimality_gap_dkk;
  mo.relative_gap = 0.0;
  StatusOr<MilpResult> solved = SolveMilp(built->milp, mo);
  if (!solved.ok()) return solved.status();
  if (!solved->has_solution()) {
    return FailedPrecondition(std::string("per-room plan: the MILP solver found no plan (") +
                              MilpStatusName(solved->status) + ")");
  }
  const std::vector<double>& x = solved->values;
  const int n = L.rooms, H = L.horizon;
  RoomPlanResult out;
  out.room_heat_w = Eigen::MatrixXd::Zero(n, H);
  out.room_temperature_k = Eigen::MatrixXd::Zero(n, H);
  out.floor_temperature_k = Eigen::MatrixXd::Zero(n, H);
  FlexMpcResult& r = out.plan;
  std::vector<int8_t> schedule(static_cast<size_t>(H), 0);
  for (int j = 0; j < H; ++j) {
    const bool on = x[static_cast<size_t>(L.on[j])] > 0.5;
    schedule[static_cast<size_t>(j)] = on ? 1 : 0;
    double heat_kw = 0.0;
    Eigen::VectorXd state(2 * n);
    for (int i = 0; i < n; ++i) {
      const double q_kw = std::max(0.0, x[static_cast<size_t>(L.heat[j][i])]);
      out.room_heat_w(i, j) = q_kw * 1000.0;
      heat_kw += q_kw;
    }
    for (int s = 0; s < 2 * n; ++s) state(s) = x[static_cast<size_t>(L.state[j][s])] + L.offset_k;
    out.floor_temperature_k.col(j) = state.head(n);
    out.room_temperature_k.col(j) = state.tail(n);
    for (int i = 0; i < n; ++i) {
      out.comfort_cost_dkk += built->milp.objective()[static_cast<size_t>(L.below[j][i])] *
                                  x[static_cast<size_t>(L.below[j][i])] +
                              built->milp.objective()[static_cast<size_t>(L.cold[j][i])] *
                                  x[static_cast<size_t>(L.cold[j][i])] +
                              built->milp.objective()[static_cast<size_t>(L.warm[j][i])] *
                                  x[static_cast<size_t>(L.warm[j][i])];
      out.cold_k_h += x[static_cast<size_t>(L.cold[j][i])] * fp.step_h;
    }
    FlexHourPlan h;
    h.heat_pump_on = on;
    h.heat_power_w = on ? heat_kw * 1000.0 : 0.0;
    // The least electricity the true curve needs for the planned heat (eq. 4.22).
    const double electric_kw = on ? fp.ElectricForHeatKw(j, heat_kw) : 0.0;
    h.electric_power_w = electric_kw * 1000.0;
    h.grid_power_w = std::max(0.0, electric_kw - fp.hours[j].pv_kw) * 1000.0;
    h.pv_used_w = std::min(electric_kw, fp.hours[j].pv_kw) * 1000.0;
    h.export_power_w = std::max(fp.hours[j].pv_kw - electric_kw, 0.0) * 1000.0;
    h.export_price_dkk_per_kwh = fp.hours[j].export_price_dkk_per_kwh;
    h.price_dkk_per_kwh = fp.hours[j].price_dkk_per_kwh;
    h.mean_room_temperature_k = model_.area_weights().dot(state.tail(n));
    h.floor_temperature_k = model_.area_weights().dot(state.head(n));
    h.reference_k = model_.area_weights().dot(input.room_reference_k.col(j));
    r.energy_cost_dkk += h.price_dkk_per_kwh * h.grid_power_w / 1000.0 * fp.step_h;
    r.export_income_dkk += h.export_price_dkk_per_kwh * h.export_power_w / 1000.0 * fp.step_h;
    r.grid_energy_kwh += h.grid_power_w / 1000.0 * fp.step_h;
    r.hours.push_back(h);
  }
  r.start_cost_dkk = fp.start_cost_dkk * CountHeatPumpStarts(fp.on_before_horizon, schedule);
  r.tracking_cost_dkk = out.comfort_cost_dkk;
  r.objective_dkk = solved->objective;
  r.lower_bound_dkk = solved->best_bound;
  r.outcome = solved->status == MilpStatus::kOptimal ? SolveOutcome::kOptimal
                                                     : SolveOutcome::kBudgetReached;
  r.solve_time_ms = solved->solve_time_ms;
  r.nodes = static_cast<int>(solved->nodes);
  r.convex_solves = static_cast<int>(solved->nodes);
  const FlexBaseline baseline = EstimateSteadyThermostat(fp, house_, input.flex);
  r.baseline_energy_kwh = baseline.energy_kwh;
  r.baseline_cost_dkk = baseline.cost_dkk;
  return out;
}

}  // namespace heatmpc
