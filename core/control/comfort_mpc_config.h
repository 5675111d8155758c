#pragma once
// Settings of the comfort MPC (thesis chapter 8), as read from the house file's
// "comfort_mpc" section. Defaults are the thesis's values (section 8.4.3, Table 8.1,
// section 10.2).

namespace heatmpc {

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
  // Wall-clock budget of one solve, ms; past it the best solution so far is returned.
  double time_budget_ms = 2000.0;
};

}  // namespace heatmpc
