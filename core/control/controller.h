#pragma once
// A controller the closed-loop simulator (and the server) can drive: given the time, the
// latest measurement, the forecasts known now and the room references, it returns the
// setpoints to apply until the next step. Implemented by the rule-based baseline and by
// the MPC hierarchy (ControlLoop).
//
// Thread-safety: an instance is used by one thread at a time.

#include <string>
#include <vector>

#include "core/house/actuation.h"
#include "core/signals/signals.h"

namespace heatmpc {

class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;
  // Control period, s (900 for both the baseline and the hierarchy).
  virtual double period_s() const = 0;
  // references_k: one per room, house order. Must always return a safe instruction.
  virtual Setpoints Step(int64_t time_s, const Measurement& latest, const Forecasts& forecasts,
                         const std::vector<double>& references_k) = 0;
  // How many periods of scheduled references ahead the controller can use; 0 (the default:
  // a thermostat has no look-ahead and follows the reference in force).
  virtual int UpcomingReferencePeriods() const { return 0; }
  // The scheduled references for the next Step: entry j is every room's reference in force
  // at time_s + j * period_s (ControlStepInputs::reference_trajectory_k). Called before
  // Step when the references come from a schedule; the default ignores them.
  virtual void SetUpcomingReferences(std::vector<std::vector<double>> /*trajectory_k*/) {}
  // The actuators judged not following their commands after the last Step
  // (core/control/following.h), e.g. "valve:0.4"; empty when all follow or not judged.
  virtual std::vector<std::string> NotFollowing() const { return {}; }
  // The grid operator's limits on the heat pump as absolute intervals (core/control/
  // grid_limits.h), for every later Step until set again. The default ignores them (a
  // thermostat knows nothing of the grid; the plant still enforces a lock).
  virtual void SetGridLimits(std::vector<GridLimitInterval> /*limits*/) {}
};

}  // namespace heatmpc
