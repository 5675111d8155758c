#include "core/control/internal/flex_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/common/units.h"

namespace heatmpc {

FlexSwitchingRules::FlexSwitchingRules(int min_on_steps, int min_off_steps,
                                       const std::vector<bool>& history)
    : min_on_(std::max(1, min_on_steps)), min_off_(std::max(1, min_off_steps)) {
  if (history.empty()) {
    initial_ = min_on_ + min_off_ - 1;  // off long enough: anything goes
    return;
  }
  const bool last = history.back();
  int run = 0;
  for (auto it = history.rbegin(); it != history.rend() && *it == last; ++it) ++run;
  initial_ = last ? std::min(run, min_on_) - 1 : min_on_ + std::min(run, min_off_) - 1;
}

int SwitchingRuleSteps(double min_time_s, double step_s) {
  return std::max(1, static_cast<int>(std::ceil(min_time_s / step_s - 1e-9)));
}

FlexSwitchingHistory FlexSwitchingHistoryFor(int min_on_steps, int min_off_steps, double step_s,
                                             bool on, double seconds_in_state_s) {
  const int longest = std::max({1, min_on_steps, min_off_steps});  // binds neither rule
  FlexSwitchingHistory out;
  // Whole steps in the present state before the horizon, rounded down; capped where no
  // rule binds any more (this also keeps +infinity and huge values out of integer casts).
  const double whole = std::floor(seconds_in_state_s / step_s);
  if (!(whole < longest)) {  // also NaN: treat as "long ago"
    out.on_history.push_back(!on);
    out.on_history.insert(out.on_history.end(), longest, on);
    return out;
  }
  const int run_steps = static_cast<int>(whole);
  if (run_steps >= 1) {
    out.on_history.push_back(!on);
    out.on_history.insert(out.on_history.end(), run_steps, on);
    return out;
  }
  // Less than one whole step in the state: the switch lies in (start of step k - 1, start
  // of step k] with k = -run_steps (0, or 1 when it happened inside the first step). The run
  // is taken to start at step k, the first step boundary at or after the switch, and to
  // last its minimum; steps 0..k-1 already carry the new state too. Before them the heat
  // pump counts as long enough in the opposite state for any switch: the switch did
  // happen, and was checked when it did.
  const int k = -run_steps;
  out.on_history.assign(longest, !on);
  out.decided.assign(k + (on ? std::max(1, min_on_steps) : std::max(1, min_off_steps)), on);
  return out;
}

void CutSwitchingHistoryAtLock(int min_on_steps, const std::vector<bool>& off_steps,
                               FlexSwitchingHistory* history) {
  const auto first_off = std::find(off_steps.begin(), off_steps.end(), true);
  if (first_off == off_steps.end()) return;
  const int lock = static_cast<int>(first_off - off_steps.begin());
  const int n = std::max(1, min_on_steps);
  // Steps the run in progress holds on: its decided on-steps, and the rest of the minimum
  // on-time of an on-run at the end of the history.
  int held = 0;
  while (held < static_cast<int>(history->decided.size()) && history->decided[held]) ++held;
  const std::vector<bool>& past = history->on_history;
  if (!past.empty() && past.back()) {
    int run = 0;
    for (auto it = past.rbegin(); it != past.rend() && *it; ++it) ++run;
    held = std::max(held, n - run);
  }
  if (held <= lock) return;
  history->on_history.assign(1, false);
  history->on_history.insert(history->on_history.end(), n, true);
  history->decided.assign(lock, true);
}

int FlexSwitchingRules::Next(int state, int value) const {
  if (state < min_on_) {  // on for r = state + 1 steps
    const int r = state + 1;
    if (value == 1) return std::min(r + 1, min_on_) - 1;
    return r >= min_on_ ? min_on_ : -1;
  }
  const int r = state - min_on_ + 1;  // off for r steps
  if (value == 0) return min_on_ + std::min(r + 1, min_off_) - 1;
  return r >= min_off_ ? 0 : -1;
}

bool FlexSwitchingRules::Propagate(const std::vector<int8_t>& fixed,
                                   std::vector<std::array<bool, 2>>* feasible) const {
  const int h = static_cast<int>(fixed.size()), n = state_count();
  std::vector<std::vector<char>> reach(h + 1, std::vector<char>(n, 0));
  std::vector<std::vector<char>> alive(h + 1, std::vector<char>(n, 0));
  reach[0][initial_] = 1;
  for (int j = 0; j < h; ++j) {
    for (int s = 0; s < n; ++s) {
      if (!reach[j][s]) continue;
      for (int v = 0; v < 2; ++v) {
        if (fixed[j] >= 0 && fixed[j] != v) continue;
        const int t = Next(s, v);
        if (t >= 0) reach[j + 1][t] = 1;
      }
    }
  }
  std::fill(alive[h].begin(), alive[h].end(), 1);  // no rule binds past the horizon
  for (int j = h - 1; j >= 0; --j) {
    for (int s = 0; s < n; ++s) {
      for (int v = 0; v < 2 && !alive[j][s]; ++v) {
        if (fixed[j] >= 0 && fixed[j] != v) continue;
        const int t = Next(s, v);
        if (t >= 0 && alive[j + 1][t]) alive[j][s] = 1;
      }
    }
  }
  if (!alive[0][initial_]) return false;
  feasible->assign(h, {false, false});
  for (int j = 0; j < h; ++j) {
    for (int s = 0; s < n; ++s) {
      if (!reach[j][s] || !alive[j][s]) continue;
      for (int v = 0; v < 2; ++v) {
        if (fixed[j] >= 0 && fixed[j] != v) continue;
        const int t = Next(s, v);
        if (t >= 0 && alive[j + 1][t]) (*feasible)[j][v] = true;
      }
    }
  }
  return true;
}

bool FlexSwitchingRules::Closest(const std::vector<int8_t>& fixed,
                                 const std::vector<double>& target,
                                 std::vector<int8_t>* schedule) const {
  const int h = static_cast<int>(fixed.size()), n = state_count();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> cost(h + 1, std::vector<double>(n, inf));
  std::vector<std::vector<int>> from(h + 1, std::vector<int>(n, -1));
  std::vector<std::vector<int8_t>> value(h + 1, std::vector<int8_t>(n, 0));
  cost[0][initial_] = 0.0;
  for (int j = 0; j < h; ++j) {
    for (int s = 0; s < n; ++s) {
      if (cost[j][s] == inf) continue;
      for (int v = 0; v < 2; ++v) {
        if (fixed[j] >= 0 && fixed[j] != v) continue;
        const int t = Next(s, v);
        if (t < 0) continue;
        // Ties (target exactly 0.5) go to "off", the cheaper guess.
        const double c = cost[j][s] + std::abs(v - target[j]) + (v == 1 ? 1e-9 : 0.0);
        if (c < cost[j + 1][t]) {
          cost[j + 1][t] = c;
          from[j + 1][t] = s;
          value[j + 1][t] = static_cast<int8_t>(v);
        }
      }
    }
  }
  int best = -1;
  for (int s = 0; s < n; ++s) {
    if (cost[h][s] < inf && (best < 0 || cost[h][s] < cost[h][best])) best = s;
  }
  if (best < 0) return false;
  schedule->assign(h, 0);
  for (int j = h; j > 0; --j) {
    (*schedule)[j - 1] = value[j][best];
    best = from[j][best];
  }
  return true;
}

bool FlexSwitchingRules::IsFeasible(const std::vector<int8_t>& schedule) const {
  int s = initial_;
  for (int8_t v : schedule) {
    s = Next(s, v);
    if (s < 0) return false;
  }
  return true;
}

FlexBaseline EstimateSteadyThermostat(const FlexProblem& p, const HouseConfig& house,
                                      const FlexMpcInput& input) {
  FlexBaseline b;
  const SingleZoneConfig& z = house.single_zone;
  for (int j = 0; j < p.horizon; ++j) {
    const double heat_kw =
        std::max(0.0, z.ambient_conductance_w_per_k *
                              (input.reference_k[j] - input.ambient_temperature_k[j]) -
                          z.solar_gain_w * input.solar_intensity[j]) /
        1000.0;
    const double min_kw = p.hours[j].heat_min_kw;
    const double electric_kw = heat_kw <= 0.0      ? 0.0
                               : heat_kw >= min_kw ? p.ElectricForHeatKw(j, heat_kw)
                                                   : p.electric_min_kw * heat_kw / min_kw;
    const double grid_kw = std::max(0.0, electric_kw - p.hours[j].pv_kw);
    b.energy_kwh += electric_kw * p.step_h;
    b.cost_dkk += p.hours[j].price_dkk_per_kwh * grid_kw * p.step_h;
  }
  return b;
}

double FlexProblem::ElectricForHeatKw(int hour, double heat_kw) const {
  // c2 COP e^2 + c1 COP e + (k0 + c0 COP - P_h) = 0; the rising branch is the smaller root
  // (eq. 4.22), written as 2c / (-b - sqrt(D)) to avoid cancellation.
  const double cop = hours[hour].cop_carnot;
  const double a = c2_per_kw * cop, b = c1 * cop, c = k0_kw + c0_kw * cop - heat_kw;
  const double e_max = hours[hour].electric_max_kw;
  double e = e_max;
  if (a == 0.0) {
    e = -c / b;
  } else {
    const double d = b * b - 4.0 * a * c;
    if (d >= 0.0) e = 2.0 * c / (-b - std::sqrt(d));
  }
  return std::clamp(e, electric_min_kw, e_max);
}

std::vector<bool> FlexForcedOffSteps(const HeatPumpConfig& heat_pump,
                                     const std::vector<bool>& heat_pump_locked,
                                     const std::vector<double>& electric_power_max_w, int steps) {
  std::vector<bool> off(std::max(steps, 0), false);
  for (int j = 0; j < steps; ++j) {
    off[j] = (j < static_cast<int>(heat_pump_locked.size()) && heat_pump_locked[j]) ||
             (j < static_cast<int>(electric_power_max_w.size()) &&
              electric_power_max_w[j] < heat_pump.electric_power_min_w);
  }
  return off;
}

namespace {

bool AllFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// Below this lift the Carnot COP T_out / (T_out - T_a) (eq. 4.17) grows without bound or
// turns negative; hours that warm need no heat, so the lift is held at this floor.
constexpr double kMinimumLiftK = 5.0;

}  // namespace

StatusOr<FlexProblem> BuildFlexProblem(const HouseConfig& house, const SingleZoneModel& model,
                                       const FlexMpcInput& input) {
  const FlexMpcConfig& config = house.flex_mpc;
  const HeatPumpConfig& hp = house.heat_pump;
  const int h = config.horizon_steps;
  auto check_size = [&](const std::vector<double>& v, const char* name) -> Status {
    if (static_cast<int>(v.size()) != h) {
      return InvalidArgument(std::string(name) + " has " + std::to_string(v.size()) +
                             " entries; the horizon is " + std::to_string(h) + " steps");
    }
    if (!AllFinite(v)) return InvalidArgument(std::string(name) + " has a non-finite entry");
    return Status::Ok();
  };
  for (auto [v, name] :
       {std::pair{&input.ambient_temperature_k, "ambient_temperature_k"},
        std::pair{&input.solar_intensity, "solar_intensity"},
        std::pair{&input.price_dkk_per_kwh, "price_dkk_per_kwh"},
        std::pair{&input.pv_power_w, "pv_power_w"}, std::pair{&input.reference_k, "reference_k"}}) {
    if (Status s = check_size(*v, name); !s.ok()) return s;
  }
  if (!input.state_k.allFinite()) return InvalidArgument("state_k must be finite");
  if (!std::isfinite(input.heat_disturbance_w)) {
    return InvalidArgument("heat_disturbance_w must be finite");
  }
  if (!input.heat_gains_w.empty() &&
      static_cast<int>(input.heat_gains_w.size()) != config.horizon_steps) {
    return InvalidArgument("heat_gains_w must be empty or hold one value per step");
  }
  for (double g : input.heat_gains_w) {
    if (!std::isfinite(g)) return InvalidArgument("heat_gains_w must be finite");
  }
  if (!std::isfinite(input.supply_temperature_k) || input.supply_temperature_k <= 0.0) {
    return InvalidArgument("supply_temperature_k must be finite and positive (kelvin)");
  }
  for (double pv : input.pv_power_w) {
    if (pv < 0.0) return InvalidArgument("pv_power_w must be >= 0");
  }
  if (!input.export_price_dkk_per_kwh.empty()) {
    if (Status s = check_size(input.export_price_dkk_per_kwh, "export_price_dkk_per_kwh");
        !s.ok()) {
      return s;
    }
  }
  for (double t : input.ambient_temperature_k) {
    if (t <= 0.0) return InvalidArgument("ambient_temperature_k must be in kelvin (> 0)");
  }
  if (!input.heat_pump_locked.empty() && static_cast<int>(input.heat_pump_locked.size()) != h) {
    return InvalidArgument("heat_pump_locked must be empty or hold one value per step");
  }
  if (!input.electric_power_max_w.empty() &&
      static_cast<int>(input.electric_power_max_w.size()) != h) {
    return InvalidArgument("electric_power_max_w must be empty or hold one value per step");
  }
  for (double cap : input.electric_power_max_w) {
    if (std::isnan(cap) || cap < 0.0) {
      return InvalidArgument("electric_power_max_w must be >= 0 W (+infinity: no cap)");
    }
  }

  FlexProblem p;
  p.horizon = h;
  p.step_h = model.sample_time_s() / kSecondsPerHour;
  p.k0_kw = hp.k0_w / 1000.0;
  p.c0_kw = hp.c0_w / 1000.0;
  p.c1 = hp.c1;
  p.c2_per_kw = hp.c2_per_w * 1000.0;
  p.electric_min_kw = hp.electric_power_min_w / 1000.0;
  p.electric_max_kw = hp.electric_power_max_w / 1000.0;
  p.min_on_steps = SwitchingRuleSteps(hp.min_on_time_s, model.sample_time_s());
  p.min_off_steps = SwitchingRuleSteps(hp.min_off_time_s, model.sample_time_s());

  const double supply_k =
      std::clamp(input.supply_temperature_k, KelvinFromCelsius(hp.supply_temperature_min_c),
                 KelvinFromCelsius(hp.supply_temperature_max_c));
  p.hours.resize(h);
  for (int j = 0; j < h; ++j) {
    FlexHourData& d = p.hours[j];
    d.cop_carnot = supply_k / std::max(supply_k - input.ambient_temperature_k[j], kMinimumLiftK);
    d.pv_kw = input.pv_power_w[j] / 1000.0;
    d.price_dkk_per_kwh = input.price_dkk_per_kwh[j];
    const double import_dkk_per_kwh = std::max(d.price_dkk_per_kwh, 0.0);
    d.export_price_dkk_per_kwh =
        input.export_price_dkk_per_kwh.empty()
            ? 0.0
            : std::clamp(input.export_price_dkk_per_kwh[j], 0.0, import_dkk_per_kwh);
    d.grid_cost_dkk_per_kw = (import_dkk_per_kwh - d.export_price_dkk_per_kwh) * p.step_h;
    d.electric_cost_dkk_per_kw = d.export_price_dkk_per_kwh * p.step_h;
    d.reference_k = input.reference_k[j];
  }
  const std::vector<bool> forced_off =
      FlexForcedOffSteps(hp, input.heat_pump_locked, input.electric_power_max_w, h);
  for (int j = 0; j < h; ++j) {
    FlexHourData& d = p.hours[j];
    d.electric_max_kw = p.electric_max_kw;
    d.heat_min_kw = p.CurveKw(j, p.electric_min_kw, 1.0);
    d.heat_max_kw = p.CurveKw(j, p.electric_max_kw, 1.0);
    if (!(d.heat_min_kw > 0.0) || !(d.heat_max_kw > d.heat_min_kw)) {
      return InvalidArgument("heat-pump curve gives no positive, rising heat range at step " +
                             std::to_string(j));
    }
    // Grid limits: a lock, or a cap below P_e,min, forces the step off; a cap in the
    // range lowers the step's electric and so its heat maximum (the curve rises in P_e).
    const double cap_kw = input.electric_power_max_w.empty()
                              ? std::numeric_limits<double>::infinity()
                              : input.electric_power_max_w[j] / 1000.0;
    d.forced_off = forced_off[j];
    if (!d.forced_off && cap_kw < p.electric_max_kw) {
      d.electric_max_kw = cap_kw;
      d.heat_max_kw = p.CurveKw(j, cap_kw, 1.0);
    }
    if (d.forced_off && j < static_cast<int>(input.heat_pump_on_decided.size()) &&
        input.heat_pump_on_decided[j]) {
      const bool locked = !input.heat_pump_locked.empty() && input.heat_pump_locked[j];
      return InvalidArgument(
          "heat_pump_on_decided: step " + std::to_string(j) + " is decided on, but " +
          (locked ? std::string("heat_pump_locked locks the heat pump then")
                  : "electric_power_max_w caps it below its minimum electric power then"));
    }
  }

  // Lifting (eqs. 9.9-9.13). Column j of G is the room response to 1 kW held in step j.
  const Eigen::Matrix2d& a = model.a_d();
  const Eigen::Vector2d b_kw = model.b_d() * 1000.0;
  std::vector<Eigen::Vector2d> response(h);  // A^i B
  response[0] = b_kw;
  for (int i = 1; i < h; ++i) response[i] = a * response[i - 1];
  p.room_gain_k_per_kw = Eigen::MatrixXd::Zero(h, h);
  for (int i = 0; i < h; ++i) {
    for (int j = 0; j <= i; ++j) p.room_gain_k_per_kw(i, j) = response[i - j](1);
  }
  p.free_room_k.resize(h);
  Eigen::Vector2d x = input.state_k;
  for (int i = 0; i < h; ++i) {
    // The KF's heat disturbance (offset-free estimation) is a known input held over the
    // horizon; it only shifts the free response, so the problem's structure is unchanged.
    x = model.Step(x, 0.0, Disturbance{input.solar_intensity[i], input.ambient_temperature_k[i]}) +
        model.g_d() * input.heat_disturbance_w;
    if (!input.heat_gains_w.empty()) x += model.g_d() * input.heat_gains_w[i];
    p.free_room_k(i) = x(1);
  }
  p.start_cost_dkk = config.start_cost_dkk;
  p.on_before_horizon = !input.heat_pump_on_history.empty() && input.heat_pump_on_history.back();
  p.tracking_weight_dkk_per_k2 = config.tracking_weight_dkk_per_k2;
  p.terminal_weight_dkk_per_k2 = config.terminal_slack_weight_dkk_per_k2;
  p.weight_dkk_per_k2 = Eigen::VectorXd::Constant(h, config.tracking_weight_dkk_per_k2);
  p.weight_dkk_per_k2(h - 1) += config.terminal_slack_weight_dkk_per_k2;
  // A lower reference (a night setback, an away period) is a floor, not a target: the
  // house may coast down to it. Tracking it symmetrically would charge the warmth the slab
  // keeps from the evening as much as a cold morning, and make pre-heating for the next
  // comfort period cost twice. So in an hour whose reference is below the horizon's highest,
  // the target is the free response (no heat from now on) clamped into [reference,
  // highest]: coasting costs nothing, heating above the coast costs, and falling below the
  // setback costs as before. With one reference over the horizon (no schedule) the target
  // is the reference itself, exactly as eq. 9.15.
  const double highest_k = *std::max_element(input.reference_k.begin(), input.reference_k.end());
  Eigen::VectorXd r(h);
  for (int i = 0; i < h; ++i) {
    r(i) = std::max(input.reference_k[i], std::min(p.free_room_k(i), highest_k));
    p.hours[i].reference_k = r(i);
  }
  const Eigen::VectorXd e0 = p.free_room_k - r;
  const Eigen::MatrixXd wg = p.weight_dkk_per_k2.asDiagonal() * p.room_gain_k_per_kw;
  p.hessian = 2.0 * p.room_gain_k_per_kw.transpose() * wg;
  p.hessian = 0.5 * (p.hessian + p.hessian.transpose()).eval();
  p.gradient = 2.0 * wg.transpose() * e0;
  p.constant_dkk = e0.dot(p.weight_dkk_per_k2.asDiagonal() * e0);
  return p;
}

FlexMpcResult EvaluateFlexPlan(const FlexProblem& problem, const SingleZoneModel& model,
                               const FlexMpcInput& input, const std::vector<int8_t>& schedule,
                               const Eigen::VectorXd& heat_kw) {
  FlexMpcResult r;
  const int h = problem.horizon;
  r.hours.resize(h);
  Eigen::Vector2d x = input.state_k;
  for (int j = 0; j < h; ++j) {
    const FlexHourData& d = problem.hours[j];
    FlexHourPlan& plan = r.hours[j];
    plan.heat_pump_on = schedule[j] == 1;
    double heat = 0.0, electric = 0.0;
    if (plan.heat_pump_on) {
      heat = std::clamp(heat_kw(j), d.heat_min_kw, d.heat_max_kw);
      electric = problem.ElectricForHeatKw(j, heat);
    }
    const double grid = std::max(electric - d.pv_kw, 0.0);
    plan.heat_power_w = heat * 1000.0;
    plan.electric_power_w = electric * 1000.0;
    plan.grid_power_w = grid * 1000.0;
    plan.pv_used_w = std::min(electric, d.pv_kw) * 1000.0;
    plan.export_power_w = std::max(d.pv_kw - electric, 0.0) * 1000.0;
    plan.export_price_dkk_per_kwh = d.export_price_dkk_per_kwh;
    plan.price_dkk_per_kwh = d.price_dkk_per_kwh;
    plan.reference_k = d.reference_k;
    x = model.Step(x, plan.heat_power_w,
                   Disturbance{input.solar_intensity[j], input.ambient_temperature_k[j]}) +
        model.g_d() * input.heat_disturbance_w;
    if (!input.heat_gains_w.empty()) x += model.g_d() * input.heat_gains_w[j];
    plan.floor_temperature_k = x(0);
    plan.mean_room_temperature_k = x(1);
    const double error = x(1) - d.reference_k;
    r.tracking_cost_dkk += problem.tracking_weight_dkk_per_k2 * error * error;
    r.grid_energy_kwh += grid * problem.step_h;
    r.energy_cost_dkk += d.price_dkk_per_kwh * grid * problem.step_h;
    r.export_income_dkk +=
        d.export_price_dkk_per_kwh * std::max(d.pv_kw - electric, 0.0) * problem.step_h;
    r.objective_dkk += d.grid_cost_dkk_per_kw * grid + d.electric_cost_dkk_per_kw * electric;
  }
  const double terminal_error =
      r.hours.back().mean_room_temperature_k - problem.hours.back().reference_k;
  r.terminal_slack_k = std::abs(terminal_error);
  r.terminal_cost_dkk = problem.terminal_weight_dkk_per_k2 * terminal_error * terminal_error;
  r.start_cost_dkk = problem.StartCostDkk(schedule);
  r.objective_dkk += r.tracking_cost_dkk + r.terminal_cost_dkk + r.start_cost_dkk;
  return r;
}

double FlexProblem::StartCostDkk(const std::vector<int8_t>& schedule) const {
  if (start_cost_dkk <= 0.0) return 0.0;
  return start_cost_dkk * CountHeatPumpStarts(on_before_horizon, schedule);
}

}  // namespace heatmpc
