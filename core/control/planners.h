#pragma once
// The two MPC layers as ControlLoop sees them. ControlLoop does the scheduling, the
// forecast handling and the fail-safes; a planner only solves. Adapters from the concrete
// FlexMpc and ComfortMpc live in mpc_planners.cc.

#include <Eigen/Dense>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/signals/signals.h"

namespace heatmpc {

// Everything the flex MPC needs for one hourly plan; vectors have one entry per hour of
// the horizon, starting at hour_start_s.
struct FlexRequest {
  int64_t hour_start_s = 0;
  Eigen::Vector2d single_zone_state_k = Eigen::Vector2d::Zero();  // KF mean [T_f; T_r]
  std::vector<double> ambient_temperature_k;
  std::vector<double> solar_intensity;
  std::vector<double> price_dkk_per_kwh;
  std::vector<double> pv_power_w;
  std::vector<double> mean_reference_k;
  double heat_disturbance_w = 0.0;    // the KF's estimate, W into the air (0: none)
  double supply_temperature_k = 0.0;  // for COP_carnot, as in the thesis
  bool heat_pump_on = false;
  // How long the heat pump has been in heat_pump_on at hour_start_s, s: hour_start_s minus
  // the time of its last switch. Negative when it switched after hour_start_s (a replan
  // within the hour); +infinity when it never switched.
  double seconds_in_state_s = std::numeric_limits<double>::infinity();
  // The grid operator's limits per hour (GridLimitsForSteps, core/control/grid_limits.h):
  // hours a lock overlaps, and the smallest cap overlapping each hour, W (+infinity: none).
  // Each empty (no limits) or one entry per hour.
  std::vector<bool> heat_pump_locked;
  std::vector<double> electric_power_max_w;
  // For the per-room upper layer (flex_mpc.upper_layer "per_room"; empty otherwise): the
  // EKF mean [T_f; T_r], the references of every room in force at the end of each hour
  // (one vector per hour, one value per room), and the EKF's heat disturbance per room, W.
  Eigen::VectorXd multizone_state_k;
  std::vector<std::vector<double>> room_reference_k;
  std::vector<double> room_heat_disturbance_w;
  double time_budget_ms = 0.0;
};

class FlexPlanner {
 public:
  virtual ~FlexPlanner() = default;
  // A usable plan (possibly not proven optimal), or an error when none could be made.
  virtual StatusOr<BudgetPlan> Plan(const FlexRequest& request) const = 0;
};

// Everything the comfort MPC needs for one 15-minute decision; per-step vectors have one
// entry per step of its horizon (the steps after the current one).
struct ComfortRequest {
  Eigen::VectorXd multizone_state_k;  // EKF mean [T_f; T_r]
  std::vector<double> ambient_temperature_k;
  std::vector<double> solar_intensity;
  std::vector<double> heat_budget_w;  // the plan's P_h for each quarter-hour ahead
  std::vector<double> references_k;   // one per room
  // The EKF's heat disturbance per room, W into the air (empty: none).
  std::vector<double> room_heat_disturbance_w;
  // When the decision's first step starts (the slot), for the house's daily gains profile.
  int64_t time_s = 0;
  // The least heat the running compressor gives, W (0: no minimum).
  double min_heat_w = 0.0;
  // The lowest first supply command that does not stop the running compressor, K (0: none).
  double min_first_supply_k = 0.0;
  // What the heat pump's actuation profile can deliver now (ComfortMpcInputs, same names;
  // core/control/actuation.h): 0, 0 and empty for supply_setpoint.
  double supply_lower_k = 0.0;
  double supply_upper_k = 0.0;
  std::vector<double> first_supply_choices_k;
  // Valves fixed at a state (ComfortMpcInputs::valve_fixed); empty: all free.
  std::vector<int8_t> valve_fixed;
  // Per step, one per room: the references in force at the end of each step (a schedule);
  // empty: references_k at every step.
  std::vector<std::vector<double>> step_references_k;
  double time_budget_ms = 0.0;
};

struct ComfortDecision {
  std::vector<bool> valves_open;             // one per room
  std::vector<double> supply_temperature_k;  // one per step; the first is applied
  SolveOutcome outcome = SolveOutcome::kOptimal;
  double solve_time_ms = 0.0;
  std::string violated;           // soft constraints violated, comma separated; empty if none
  bool min_heat_relaxed = false;  // no valve set could take the minimum heat
};

class ComfortPlanner {
 public:
  virtual ~ComfortPlanner() = default;
  virtual StatusOr<ComfortDecision> Decide(const ComfortRequest& request) const = 0;
};

}  // namespace heatmpc
