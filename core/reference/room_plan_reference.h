#pragma once
// An independent reference for the per-room upper layer (core/control/room_plan_mpc.h), for
// tests and `heatmpc bench flex --per-room --verify`: every on/off schedule the switching
// rules allow, each one's remaining LP (the plan's MILP with the on/off columns fixed)
// solved by Ipopt as a QP with a zero Hessian; the best is the global optimum of the MILP.
// It shares the problem (RoomPlanMpc::Build) but no solver code with RoomPlanMpc, whose
// branch and bound runs Clp's simplex. Short horizons only: 2^H patterns, dense matrices.
//
// Thread-safety: holds IpoptProcessMutex() for each solve (through SolveQpWithIpopt).

#include <cstdint>
#include <vector>

#include "core/common/status.h"
#include "core/control/room_plan_mpc.h"

namespace heatmpc {

struct RoomPlanReferenceResult {
  double objective_dkk = 0.0;
  std::vector<int8_t> schedule;  // the best schedule's on/off per step
  int schedules_solved = 0;      // schedules the rules allow and Ipopt solved
  double solve_time_ms = 0.0;
};

// kInvalidArgument for a horizon above 12 steps or a bad input; kFailedPrecondition when
// no schedule could be solved.
StatusOr<RoomPlanReferenceResult> SolveRoomPlanByEnumeration(const RoomPlanMpc& mpc,
                                                             const RoomPlanInput& input);

}  // namespace heatmpc
