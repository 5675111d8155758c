#pragma once
// The flex MPC's problem for one solve, in solver units (kW, K, DKK), built once per Solve
// and shared by the tailored solver (flex_relaxation.h, flex_mpc.cc) and the references.
//
// Lifting (eqs. 9.9-9.15): with u = P_h in kW per step, the mean room temperatures at the
// end of steps 1..H are y = y_free + G u, G lower triangular, G(i, j) = C A_d^(i-j) B_d.
// Tracking plus soft terminal constraint (eqs. 9.15, 9.17, 9.39): minimising S gamma^2
// subject to -gamma <= y_H - r_H <= gamma gives gamma = |y_H - r_H|, so the terminal term is
// S (y_H - r_H)^2 and both fold into one quadratic 1/2 u'Qu + q'u + constant.
//
// Thread-safety: plain values.

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <vector>

#include "core/common/status.h"
#include "core/control/flex_mpc_types.h"
#include "core/house/house.h"
#include "core/model/single_zone_model.h"

namespace heatmpc {

// Heat-pump on/off rules as an automaton over the schedule: after switching off it stays
// off for min_off_steps (eq. 9.24, M = 3 at 1 h), after switching on it stays on for
// min_on_steps. States: "on for r steps" (r = 1..N, capped) and "off for r steps"
// (r = 1..M, capped).
class FlexSwitchingRules {
 public:
  FlexSwitchingRules(int min_on_steps, int min_off_steps, const std::vector<bool>& history);

  int state_count() const { return min_on_ + min_off_; }
  int initial_state() const { return initial_; }
  // Next state after value v (0 off, 1 on) from state s, or -1 when not allowed.
  int Next(int state, int value) const;

  // fixed[j] is -1 (free), 0 or 1. Fills feasible[j][v] with whether some schedule that
  // respects the rules and every fixed value has delta_j = v. Returns false if none exists.
  bool Propagate(const std::vector<int8_t>& fixed,
                 std::vector<std::array<bool, 2>>* feasible) const;
  // The feasible schedule agreeing with `fixed` that minimises sum |delta_j - target_j|
  // (Viterbi over the automaton). Returns false if none exists.
  bool Closest(const std::vector<int8_t>& fixed, const std::vector<double>& target,
               std::vector<int8_t>* schedule) const;
  bool IsFeasible(const std::vector<int8_t>& schedule) const;

 private:
  int min_on_ = 1, min_off_ = 1, initial_ = 0;
};

// The on/off history the switching rules need (FlexMpcInput::heat_pump_on_history and
// heat_pump_on_decided), from what the control loop knows: the heat pump is `on` and
// entered that state seconds_in_state_s before the horizon's first step starts. That time
// is negative when the switch happened inside the first step (a replan within the hour
// after a switch at one of its quarter-hours), and +infinity when it never switched.
// Whole steps are counted down, so the rules hold at least as long as the true minimum on-
// and off-times (section 4.3.2): the run is taken to start at the first step boundary at
// or after the switch, and every step from the first one to the end of the run's minimum
// time is decided. Example (1 h steps, minimum on-time 1 h): on since 01:30, horizon from
// 01:00 (seconds_in_state_s = -1800): steps 01:00 and 02:00 are decided on.
// A minimum on- or off-time in whole steps, rounded up: a 3 h minimum off-time at 1 h steps
// is M = 3 (eq. 9.24); at least 1.
int SwitchingRuleSteps(double min_time_s, double step_s);

struct FlexSwitchingHistory {
  std::vector<bool> on_history;
  std::vector<bool> decided;
};
FlexSwitchingHistory FlexSwitchingHistoryFor(int min_on_steps, int min_off_steps, double step_s,
                                             bool on, double seconds_in_state_s);

// A lock ends the heat pump's run in progress whatever its minimum on-time (the grid
// operator switches the pump off; FlexMpcInput::heat_pump_locked). `off_steps[j]` is true
// where the pump must be off (a lock, or a cap below its minimum electric power). When the
// run the history or the decided steps hold on reaches the first such step, the history
// becomes "on for min_on_steps" (the run may end there) and only the steps before it stay
// decided on, so the off-run, and with it the minimum off-time, starts at that step. Other
// histories are left as they are; a plan never starts a run that a lock would cut short.
void CutSwitchingHistoryAtLock(int min_on_steps, const std::vector<bool>& off_steps,
                               FlexSwitchingHistory* history);
// The steps the grid limits force off (FlexMpcInput::heat_pump_locked and
// electric_power_max_w, each empty or one entry per step): locked, or capped below the heat
// pump's minimum electric power. `steps` entries.
std::vector<bool> FlexForcedOffSteps(const HeatPumpConfig& heat_pump,
                                     const std::vector<bool>& heat_pump_locked,
                                     const std::vector<double>& electric_power_max_w, int steps);

struct FlexHourData {
  double cop_carnot = 0.0;   // eq. 4.17 with the solve's supply temperature
  double heat_min_kw = 0.0;  // P_h(P_e,min) (eq. 4.18)
  double heat_max_kw = 0.0;  // P_h(electric_max_kw)
  // The highest electric power this step: P_e,max, or the grid operator's cap when lower.
  double electric_max_kw = 0.0;
  // Off whatever the plan: a lock, or a cap below P_e,min (FlexMpcInput grid limits).
  bool forced_off = false;
  double pv_kw = 0.0;
  double price_dkk_per_kwh = 0.0;  // as given
  // The export price the optimiser uses: the given one in [0, max(price, 0)] (a plan never
  // buys to sell; a negative export price counts as 0, as a negative import price does, so
  // the heat pump's electricity never has a negative cost and the relaxation stays a bound
  // the evaluated plans attain), DKK/kWh; 0 without export prices.
  double export_price_dkk_per_kwh = 0.0;
  // What the optimiser charges per kW held one step (docs/flex-mpc.md, "Import and export"):
  // with import g >= max(P_e - P_pv, 0) and export x = P_pv - P_e + g, the money
  // p_i g - p_x x is (p_i - p_x) g + p_x P_e less the constant p_x P_pv, so
  //   grid:     (max(price, 0) - export) * step_h
  //   electric: export * step_h
  // and p_i >= p_x makes the least import optimal: exact, export never above the PV.
  double grid_cost_dkk_per_kw = 0.0;
  double electric_cost_dkk_per_kw = 0.0;
  double reference_k = 0.0;
};

struct FlexProblem {
  int horizon = 0;
  double step_h = 1.0;
  // eq. 4.18 in kW: P_h = k0 + (c0 + c1 P_e + c2 P_e^2) COP.
  double k0_kw = 0.0, c0_kw = 0.0, c1 = 0.0, c2_per_kw = 0.0;
  double electric_min_kw = 0.0, electric_max_kw = 0.0;  // the heat pump's P_e range
  std::vector<FlexHourData> hours;
  Eigen::MatrixXd room_gain_k_per_kw;       // G, H x H
  Eigen::VectorXd free_room_k;              // y_free, H
  double tracking_weight_dkk_per_k2 = 0.0;  // Q_i (eq. 9.31: equal over the horizon)
  double terminal_weight_dkk_per_k2 = 0.0;  // S (eq. 9.32)
  double start_cost_dkk = 0.0;              // per off -> on switch (FlexMpcConfig)
  bool on_before_horizon = false;           // the heat pump's state just before step 0
  // Starts of a schedule's fixed steps that every completion has (both ends of a switch
  // fixed; -1 free), times start_cost_dkk: a valid lower bound on its start cost.
  double StartCostDkk(const std::vector<int8_t>& schedule) const;
  Eigen::VectorXd weight_dkk_per_k2;  // Q_i, plus S on the last step; H
  Eigen::MatrixXd hessian;            // 2 G' W G
  Eigen::VectorXd gradient;           // 2 G' W (y_free - r)
  double constant_dkk = 0.0;          // (y_free - r)' W (y_free - r)
  int min_on_steps = 1, min_off_steps = 1;

  // Heat the curve allows at electric power e (kW) and on/off value delta in [0, 1]:
  // the convex relaxation (k0 + c0 COP) delta + COP (c1 e + c2 e^2) (docs/model-notes.md).
  double CurveKw(int hour, double electric_kw, double delta) const {
    const double cop = hours[hour].cop_carnot;
    return (k0_kw + c0_kw * cop) * delta +
           cop * (c1 * electric_kw + c2_per_kw * electric_kw * electric_kw);
  }
  // The least electric power (kW) that delivers heat_kw when on: max(P_e,min, eq. 4.22),
  // at most the step's electric_max_kw.
  double ElectricForHeatKw(int hour, double heat_kw) const;
  // Tracking + terminal cost of a heat sequence (kW, H entries), DKK.
  double QuadraticCostDkk(const Eigen::VectorXd& heat_kw) const {
    return 0.5 * heat_kw.dot(hessian * heat_kw) + gradient.dot(heat_kw) + constant_dkk;
  }
};

// Validates the input against the config and builds the problem. Errors: kInvalidArgument
// naming the offending field (also a decided on-step that a grid limit forces off).
StatusOr<FlexProblem> BuildFlexProblem(const HouseConfig& house, const SingleZoneModel& model,
                                       const FlexMpcInput& input);

// The plan's own estimate of what a thermostat would use over the horizon, for people
// comparing (labelled an estimate): every hour the heat that holds the single-zone model's
// room at the reference in steady state, P_h = max(0, U_a (r_j - T_a,j) - s I_s,j) (eq. 4.1
// with both derivatives zero), bought when it is needed, whatever the price; the
// electricity for it at the same COP as the plan (eq. 4.22, below P_h,min the compressor
// cycles at P_e,min), grid energy max(P_e - P_pv, 0), money at the given prices.
struct FlexBaseline {
  double energy_kwh = 0.0;  // electricity
  double cost_dkk = 0.0;
};
FlexBaseline EstimateSteadyThermostat(const FlexProblem& problem, const HouseConfig& house,
                                      const FlexMpcInput& input);

// Exact evaluation of a schedule with heat per step (kW): the least electric power for that
// heat, grid power, PV use, the predicted temperatures and all costs. heat_kw is clipped
// into [P_h,min, P_h,max] when on and set to 0 when off, so the result is always a feasible
// plan of the stated model.
FlexMpcResult EvaluateFlexPlan(const FlexProblem& problem, const SingleZoneModel& model,
                               const FlexMpcInput& input, const std::vector<int8_t>& schedule,
                               const Eigen::VectorXd& heat_kw);

}  // namespace heatmpc
