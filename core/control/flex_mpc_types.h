#pragma once
// Inputs and outputs of the flex MPC (thesis chapter 9): the upper control layer's hourly
// heat budget. Shared by FlexMpc (core/control/flex_mpc.h) and the independent reference
// solvers (core/control/flex_reference.h). SI units and kelvin; prices in DKK/kWh.
//
// Thread-safety: plain values.

#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

#include "core/signals/signals.h"

namespace heatmpc {

// One solve's data. Every per-step vector has exactly horizon_steps entries; entry j holds
// for step j, the interval [k + j, k + j + 1) that starts now (j = 0) and during which the
// decision u_j is applied. reference_k[j] is the reference for the mean room temperature at
// the end of that step, y_{k+j+1} (eq. 9.15).
struct FlexMpcInput {
  // The single-zone KF's estimate x_k = [T_f; T_r] (eq. 9.2), K.
  Eigen::Vector2d state_k = Eigen::Vector2d::Zero();
  std::vector<double> ambient_temperature_k;  // T_a forecast, K
  std::vector<double> solar_intensity;        // I_s = G / 1000 W/m2, dimensionless
  std::vector<double> price_dkk_per_kwh;      // may be negative (see docs/flex-mpc.md)
  std::vector<double> pv_power_w;             // P_pv forecast, W, >= 0
  // What a kWh of PV sent to the grid earns per step, DKK/kWh (the house's export rule,
  // core/signals/tariffs.h). Empty: nothing, PV the heat pump does not use is lost (the
  // behaviour before export prices). With it the grid balance has import and export apart
  // (docs/flex-mpc.md, "Import and export"): a kWh of PV used for heating costs what it
  // would have earned.
  std::vector<double> export_price_dkk_per_kwh;
  std::vector<double> reference_k;  // area-weighted mean room reference, K
  // Heat into the room air besides the modelled gains, W, held over the horizon: the KF's
  // disturbance estimate (offset-free MPC; 0 without one).
  double heat_disturbance_w = 0.0;
  // Known heat into the air per step besides that, W: the house's learnt daily gains summed
  // over the rooms (HouseConfig::TotalDailyGainW). Empty: none; else horizon_steps entries.
  std::vector<double> heat_gains_w;
  // Supply temperature T_out used in COP_carnot over the whole horizon (eq. 9.19: the
  // current value, as in the thesis), K. Clamped into the heat pump's supply range.
  double supply_temperature_k = 0.0;
  // The heat pump's on/off state in the last steps, oldest first, the last entry being the
  // step that just ended. Only the trailing run counts: how long the heat pump has been in
  // its present state decides whether the minimum off-time (eq. 9.24) or on-time still
  // binds at the start of the horizon (eq. 9.25). A run that reaches back to the first
  // entry is taken to have started there (conservative); earlier switches, e.g. a manual
  // restart that broke the minimum off-time, no longer bind. Empty: no restriction.
  std::vector<bool> heat_pump_on_history;
  // On/off values of the first steps of the horizon that are already decided, entry j for
  // step j (entries past the horizon are ignored). A step is decided when the heat pump
  // switched inside it or so shortly before the horizon starts that its minimum on- or
  // off-time holds it: a replan within the hour (FlexSwitchingHistoryFor). Must agree with
  // the rules given heat_pump_on_history (kInvalidArgument otherwise). Empty: none.
  std::vector<bool> heat_pump_on_decided;
  // The grid operator's limits per step (docs/flex-mpc.md, "Grid limits"); each empty (no
  // limit at all) or horizon_steps entries. heat_pump_locked[j]: some part of step j lies
  // in a lock window (EVU lock), so the heat pump is off for the whole step (conservative);
  // a locked step is never branched on, and it is off time for the minimum off-time, so a
  // pump a lock switched off restarts no earlier than min_off_time_s after it stopped. A
  // lock never shortens a run that has not had its minimum on-time: a run in progress at
  // the horizon start that a lock cuts is the caller's to shorten
  // (CutSwitchingHistoryAtLock in core/control/internal/flex_problem.h).
  std::vector<bool> heat_pump_locked;
  // electric_power_max_w[j]: the smallest cap on the heat pump's electric power that
  // overlaps step j (German section 14a dimming), W; +infinity for none. P_e <= cap in
  // every relaxation and plan; a cap below heat_pump.electric_power_min_w forces the step
  // off like a lock. Decided on-steps that a lock or such a cap forces off are
  // kInvalidArgument, naming the field.
  std::vector<double> electric_power_max_w;
};

struct FlexMpcSolveOptions {
  // Wall-clock budget, ms; <= 0 means the house file's flex_mpc.time_budget_ms. Past it the
  // best plan so far is returned with outcome kBudgetReached.
  double time_budget_ms = 0.0;
};

// The plan for one step.
struct FlexHourPlan {
  bool heat_pump_on = false;              // delta_hp (eq. 9.4)
  double heat_power_w = 0.0;              // P_h, heat into the floor
  double electric_power_w = 0.0;          // P_e, the least that delivers P_h (eq. 4.22)
  double grid_power_w = 0.0;              // P_grid = max(P_e - P_pv, 0) (eq. 9.28)
  double pv_used_w = 0.0;                 // min(P_e, P_pv)
  double export_power_w = 0.0;            // max(P_pv - P_e, 0): PV sent to the grid
  double export_price_dkk_per_kwh = 0.0;  // what it earns (0 without an export price)
  double price_dkk_per_kwh = 0.0;         // the forecast price as given
  double mean_room_temperature_k = 0.0;   // predicted T_r at the end of the step
  double floor_temperature_k = 0.0;       // predicted T_f at the end of the step
  double reference_k = 0.0;               // the reference it was tracked against
};

struct FlexMpcResult {
  std::vector<FlexHourPlan> hours;
  // The objective that was minimised (eq. 9.34), DKK: tracking + terminal + energy at the
  // optimiser's prices max(price, 0) (negative prices, docs/flex-mpc.md).
  double objective_dkk = 0.0;
  double tracking_cost_dkk = 0.0;  // sum of Q (y - r)^2 over the horizon
  double terminal_cost_dkk = 0.0;  // S gamma^2 of the soft terminal constraint (eq. 9.39)
  double start_cost_dkk = 0.0;     // start_cost_dkk per compressor start planned
  double terminal_slack_k = 0.0;   // gamma = |y_H - r_H|
  double energy_cost_dkk = 0.0;    // money: sum price * P_grid * step at the given prices
  // PV sent to the grid times its export price, summed over the plan, DKK (0 without one).
  double export_income_dkk = 0.0;
  // The plan's estimate of a thermostat over the same horizon (EstimateSteadyThermostat):
  // electricity, kWh, and money at the given prices, DKK.
  double baseline_energy_kwh = 0.0;
  double baseline_cost_dkk = 0.0;
  double grid_energy_kwh = 0.0;
  // Best lower bound on objective_dkk that branch and bound proved.
  double lower_bound_dkk = 0.0;
  // kOptimal: objective_dkk - lower_bound_dkk within the gap.
  SolveOutcome outcome = SolveOutcome::kOptimal;
  double solve_time_ms = 0.0;
  int nodes = 0;          // branch-and-bound nodes whose relaxation was solved
  int convex_solves = 0;  // all convex solves incl. heuristics

  bool proven_optimal() const { return outcome == SolveOutcome::kOptimal; }
};

// Off -> on switches of a schedule (1 on, 0 off, -1 not decided: a switch counts only when
// both its steps are decided), the heat pump being on before step 0 when on_before.
inline int CountHeatPumpStarts(bool on_before, const std::vector<int8_t>& schedule) {
  int starts = 0;
  int8_t previous = on_before ? 1 : 0;
  for (int8_t v : schedule) {
    starts += previous == 0 && v == 1 ? 1 : 0;
    previous = v;
  }
  return starts;
}

}  // namespace heatmpc
