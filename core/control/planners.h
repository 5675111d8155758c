#pragma once
// The two MPC layers as ControlLoop sees them. ControlLoop does the scheduling, the
// forecast handling and the fail-safes and builds the MPCs' own inputs; a planner only
// solves (tests put fakes here). Adapters from the concrete FlexMpc, RoomPlanMpc and
// ComfortMpc live in mpc_planners.cc.

#include <Eigen/Dense>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/control/comfort_mpc.h"
#include "core/control/flex_mpc_types.h"
#include "core/control/room_plan_mpc.h"
#include "core/signals/signals.h"

namespace heatmpc {

// One hourly plan: the MPCs' own inputs, as ControlLoop builds them. `input.flex` is the
// single-zone flex MPC's (eqs. 9.2-9.28: the KF state, the forecasts, the mean room's
// references, the switching history and the grid limits, one entry per hour from
// hour_start_s). The per-room fields of `input` (multizone_state_k, room_reference_k,
// room_heat_w, room_gains_w) are filled only when the house plans per room
// (ResolvedUpperLayer) and the EKF has an estimate; empty, the per-room planner plans the
// mean room instead and says so in the plan's note.
struct FlexPlanRequest {
  int64_t hour_start_s = 0;
  RoomPlanInput input;
  FlexMpcSolveOptions options;
};

class FlexPlanner {
 public:
  virtual ~FlexPlanner() = default;
  // A usable plan (possibly not proven optimal), or an error when none could be made.
  virtual StatusOr<BudgetPlan> Plan(const FlexPlanRequest& request) const = 0;
};

struct ComfortDecision {
  std::vector<bool> valves_open;             // one per room
  std::vector<double> supply_temperature_k;  // one per step; the first is applied
  SolveOutcome outcome = SolveOutcome::kOptimal;
  double solve_time_ms = 0.0;
  std::string violated;           // soft constraints violated, comma separated; empty if none
  bool min_heat_relaxed = false;  // no valve set could take the minimum heat
};

// The comfort MPC's decision for one 15-minute slot from its own inputs (ComfortMpcInputs:
// the EKF state, the forecast per quarter, the references, the plan's heat budget, what the
// actuation profile can deliver, the valves fixed by the following check).
class ComfortPlanner {
 public:
  virtual ~ComfortPlanner() = default;
  virtual StatusOr<ComfortDecision> Decide(const ComfortMpcInputs& inputs,
                                           const ComfortMpcOptions& options) const = 0;
};

}  // namespace heatmpc
