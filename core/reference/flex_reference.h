#pragma once
// Independent references for the flex MPC, for tests and `heatmpc bench flex --verify`.
// They share no solver code with FlexMpc: the model is written in the sparse form with the
// states as variables (x_{j+1} = A_d x_j + B_d P_h,j + E_d d_j as equality constraints,
// eq. 9.1) instead of the lifted one, the switching rules as the linear inequalities of
// eq. 9.24 (generalised to any M, plus the minimum on-time) instead of an automaton, and
// the schedules are enumerated by brute force over all 2^H patterns.
//
//  * SolveFlexScheduleWithIpopt: the convex problem of one fixed on/off schedule (Ipopt).
//  * SolveFlexByEnumeration: every schedule that respects the rules, each by Ipopt; the best
//    is the global optimum of the stated model (short horizons only: 2^H patterns).
//  * SolveFlexWithBonmin: the whole MINLP by Bonmin B-BB (docs/solvers.md: B-BB and B-OA are the
//    algorithms that did not return wrong optima).
//
// The same modelling decisions as FlexMpc (docs/flex-mpc.md): prices below zero count as
// zero in the objective, the Carnot lift is at least 5 K, the supply temperature is clamped
// into its range, an on step delivers at least P_h(P_e,min), and the grid limits (locked
// steps off, P_e under the cap) are bounds.
//
// Thread-safety: each call holds IpoptProcessMutex() for its solves; callable from any
// thread, but serialised.

#include <cstdint>
#include <vector>

#include "core/common/status.h"
#include "core/control/flex_mpc_types.h"
#include "core/house/house.h"

namespace heatmpc {

struct FlexReferenceResult {
  double objective_dkk = 0.0;    // eq. 9.34 with max(price, 0)
  std::vector<int8_t> schedule;  // on/off per step
  std::vector<double> heat_power_w;
  bool optimal = false;      // the solver reports success (optimality proven for Bonmin)
  int schedules_solved = 0;  // enumeration: convex problems solved
  double solve_time_ms = 0.0;
};

StatusOr<FlexReferenceResult> SolveFlexScheduleWithIpopt(const HouseConfig& house,
                                                         const FlexMpcInput& input,
                                                         const std::vector<int8_t>& schedule);

// Errors: kInvalidArgument for horizons above 16 steps (the enumeration is exponential).
StatusOr<FlexReferenceResult> SolveFlexByEnumeration(const HouseConfig& house,
                                                     const FlexMpcInput& input);

StatusOr<FlexReferenceResult> SolveFlexWithBonmin(const HouseConfig& house,
                                                  const FlexMpcInput& input, double time_limit_s);

// The switching rules written as eq. 9.24 (minimum off-time) and its mirror for the
// minimum on-time, checked on a full schedule with history, and agreement with the decided
// leading steps (FlexMpcInput::heat_pump_on_decided). Independent of FlexSwitchingRules.
bool FlexScheduleRespectsRules(const HouseConfig& house, const std::vector<bool>& history,
                               const std::vector<int8_t>& schedule,
                               const std::vector<bool>& decided = {});

// Whether the grid limits force step `step` off: heat_pump_locked, or electric_power_max_w
// below the heat pump's minimum electric power. Every reference fixes such steps off and
// bounds P_e by min(P_e,max, electric_power_max_w) in the others.
bool FlexStepForcedOff(const HouseConfig& house, const FlexMpcInput& input, int step);

}  // namespace heatmpc
