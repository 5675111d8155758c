#pragma once
// The control hierarchy of one house as the service drives it. The production engine
// wraps core's ControlLoop (MakeControlLoopEngine); unit tests inject a small fake so that
// routing and storage are tested without solvers.
//
// Thread-safety: an engine is immutable; Step is called by one thread at a time per state.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/control/control_loop.h"
#include "core/house/house.h"

namespace heatmpc::service {

class ControlEngine {
 public:
  virtual ~ControlEngine() = default;
  virtual double slot_s() const = 0;
  virtual int64_t SlotStart(int64_t time_s) const = 0;
  virtual ControlLoopState InitialState(int64_t time_s) const = 0;
  virtual StatusOr<ControlStepResult> Step(const ControlStepInputs& inputs,
                                           ControlLoopState* state) const = 0;
  // The fail-safe setpoint for the slot when Step threw (ControlLoop::FailSafeStep).
  virtual StatusOr<ControlStepResult> FailSafeStep(const ControlStepInputs& inputs,
                                                   ControlLoopState* state,
                                                   const std::string& reason) const = 0;
  virtual std::vector<RoomEstimate> Estimates(const ControlLoopState& state) const = 0;
  // Whether a (restored) state is of this house's model: estimator sizes match its rooms.
  virtual bool Fits(const ControlLoopState& state) const = 0;
  virtual std::string Encode(const ControlLoopState& state) const = 0;
  virtual StatusOr<ControlLoopState> Decode(const std::string& text) const = 0;
};

using ControlEngineFactory =
    std::function<StatusOr<std::unique_ptr<ControlEngine>>(const HouseConfig& house)>;

// The production engine: core's ControlLoop with the given options. `planners` picks the
// MPC layers per house (null, or null members: the production MPCs); tests inject fakes.
using PlannerChooser = std::function<ControlLoopPlanners(const HouseConfig& house)>;
ControlEngineFactory MakeControlLoopEngineFactory(const ControlLoopOptions& options,
                                                  PlannerChooser planners = nullptr);

}  // namespace heatmpc::service
