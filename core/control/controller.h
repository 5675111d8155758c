#pragma once
// A controller the closed-loop simulator (and the server) can drive: given the time, the
// latest measurement, the forecasts known now and the room references, it returns the
// setpoints to apply until the next step. Implemented by the rule-based baseline and by
// the MPC hierarchy (ControlLoop).
//
// Thread-safety: an instance is used by one thread at a time.

#include <string>
#include <vector>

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
};

}  // namespace heatmpc
