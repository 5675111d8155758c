#pragma once
// Settings of the comfort MPC (thesis chapter 8), as read from the house file's
// "comfort_mpc" section. Defaults are the thesis's values (section 8.4.3, Table 8.1,
// section 10.2).

namespace heatmpc {

// Which heat the comfort MPC tracks against the flex plan's budget (docs/comfort-mpc.md,
// "The heat it tracks").
enum class HeatTracking {
  // sum_i c q_i b_i (T_out - T_f,i): the heat the model delivers into the floor slabs
  // (eq. 3.17), the single-zone model's P_h (eq. 4.1) that the flex MPC plans.
  kDeliveredToFloors,
  // c sum_i q_i (T_out - a_i T_f,i): the thesis's regression of the heat drawn from the heat
  // pump (eq. 3.34 / 8.27), with the return temperature a_i T_f,i in kelvin.
  kConsumptionEq334,
};

struct ComfortMpcConfig {
  // Control period of the lower layer, s (thesis: 900 s).
  double sample_time_s = 900.0;
  // Prediction horizon in steps of sample_time_s (thesis: H_p = 4, one hour).
  int horizon_steps = 4;
  // Tolerance eps of the big-M constraints (eq. 8.32), K (thesis: 0.01 K).
  double big_m_epsilon_k = 0.01;
  // Bryson's rule scales (eq. 8.52): the largest acceptable room error, K, and heat error, W.
  double room_error_scale_k = 1.0;
  double heat_error_scale_w = 100.0;
  // Extra factor on the P_h tracking weight (section 10.2 tuned it by 10).
  double heat_weight_factor = 10.0;
  // Bryson scale for the supply temperature penalty R (eq. 8.52: 1 / (35 + 273.15 K)^2), K.
  double supply_temperature_scale_k = 308.15;
  // Weight of the terminal slack gamma (eq. 8.54: 1e6), per K^2 or per (100 W)^2 after scaling.
  double slack_weight = 1e6;
  // Softened floor bounds (eq. 8.32 bounds every floor to [T_f,min - eps, T_f,max + eps]).
  // A floor outside that band (e.g. already above 29 C) makes the thesis's problem
  // infeasible, so each room i gets a slack s_i >= 0, K, the largest violation over the
  // horizon, costing linear_weight * s_i + quadratic_weight * s_i^2 (cost units as above:
  // a 1 K room error for one step costs 1). The linear part is an exact penalty: when the
  // hard problem is feasible and its floor-bound multipliers are below it, the solution is
  // the thesis's own; 1e8 is far above the terminal slack's 1e6 scale.
  double floor_violation_weight_per_k = 1e8;
  double floor_violation_weight_per_k2 = 1e8;
  // The heat tracked against the budget; the thesis's is kConsumptionEq334 (house file:
  // "heat_tracking": "delivered" or "eq_3_34").
  HeatTracking heat_tracking = HeatTracking::kConsumptionEq334;
  // While the heat pump runs, make every quarter's tracked heat reach the compressor's least
  // output (P_h at P_e,min, eq. 4.18-4.19), so the chosen valves take it instead of the pump
  // stopping at low load (not in the thesis; docs/comfort-mpc.md).
  bool min_heat_while_running = false;
  // While the compressor runs, the first supply command stays at most this far below the
  // measured supply temperature, K: a heat pump stops when its supply runs more than its
  // hysteresis above the command (a low-load stop, and a real pump then locks out for
  // hours). 0: no limit (the thesis).
  double max_supply_drop_k = 0.0;
  // Wall-clock budget of one solve, ms; past it the best solution so far is returned.
  double time_budget_ms = 2000.0;
};

}  // namespace heatmpc
