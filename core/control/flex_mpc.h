#pragma once
// The flex MPC (thesis chapter 9): every hour, a plan of heat, electric and grid power and
// heat-pump on/off for the next H steps (24 h by default, up to 96 h and more), minimising
// the tracking of the mean room reference plus the grid energy bill in DKK (eq. 9.34)
// subject to the single-zone model (eq. 9.1), the heat-pump curve (eq. 9.3/9.18), its
// electric range (eq. 9.23), the minimum on- and off-times with history (eqs. 9.24-9.25)
// and the electricity balance (eqs. 9.29-9.30). docs/flex-mpc.md has the formulation.
//
// Solver: best-first branch and bound over the on/off values. Each node solves a convex
// relaxation (flex_relaxation.h: the square-root-free curve stays convex for fractional
// delta) with a tailored interior-point method; the switching rules are enforced exactly
// by propagation over an automaton (FlexSwitchingRules), so every leaf is a feasible
// schedule and every node bound is valid. The result is optimal to
// flex_mpc.optimality_gap_dkk when the outcome is kOptimal; past the time budget the best
// plan found so far is returned, flagged. There is always a plan: the first incumbent is a
// feasible schedule rounded from the root relaxation, and if even that fails, the
// all-off-where-allowed plan.
//
// Thread-safety: immutable after Create(); Solve() is const and may run concurrently. It
// does not use Ipopt.

#include "core/common/status.h"
#include "core/control/flex_mpc_types.h"
#include "core/house/house.h"
#include "core/model/single_zone_model.h"

namespace heatmpc {

class FlexMpc {
 public:
  // Builds the single-zone model at flex_mpc.sample_time_s. Errors: the house is invalid.
  static StatusOr<FlexMpc> Create(const HouseConfig& house);

  const HouseConfig& house() const { return house_; }
  const SingleZoneModel& model() const { return model_; }
  int horizon_steps() const { return house_.flex_mpc.horizon_steps; }

  // Errors: kInvalidArgument when an input vector has the wrong length or a non-finite
  // entry. A solve that ran out of time is not an error (outcome kBudgetReached).
  StatusOr<FlexMpcResult> Solve(const FlexMpcInput& input,
                                const FlexMpcSolveOptions& options = {}) const;

 private:
  FlexMpc(HouseConfig house, SingleZoneModel model)
      : house_(std::move(house)), model_(std::move(model)) {}
  HouseConfig house_;
  SingleZoneModel model_;
};

}  // namespace heatmpc
