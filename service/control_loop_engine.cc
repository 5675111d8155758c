// The production ControlEngine: a thin adapter over core's ControlLoop. Only server/
// references it, so unit tests link without the solver hierarchy.
#include "service/control_engine.h"

namespace heatmpc::service {
namespace {

class ControlLoopEngine : public ControlEngine {
 public:
  explicit ControlLoopEngine(std::unique_ptr<ControlLoop> loop) : loop_(std::move(loop)) {}
  double slot_s() const override { return loop_->slot_s(); }
  int64_t SlotStart(int64_t time_s) const override { return loop_->SlotStart(time_s); }
  ControlLoopState InitialState(int64_t time_s) const override {
    return loop_->InitialState(time_s);
  }
  StatusOr<ControlStepResult> Step(const ControlStepInputs& inputs,
                                   ControlLoopState* state) const override {
    return loop_->Step(inputs, state);
  }
  StatusOr<ControlStepResult> FailSafeStep(const ControlStepInputs& inputs, ControlLoopState* state,
                                           const std::string& reason) const override {
    return loop_->FailSafeStep(inputs, state, reason);
  }
  std::vector<RoomEstimate> Estimates(const ControlLoopState& state) const override {
    return loop_->Estimates(state);
  }
  bool Fits(const ControlLoopState& state) const override { return loop_->Fits(state); }
  std::string Encode(const ControlLoopState& state) const override {
    return EncodeControlLoopState(state);
  }
  StatusOr<ControlLoopState> Decode(const std::string& text) const override {
    return DecodeControlLoopState(text);
  }

 private:
  std::unique_ptr<ControlLoop> loop_;
};

}  // namespace

ControlEngineFactory MakeControlLoopEngineFactory(const ControlLoopOptions& options,
                                                  PlannerChooser planners) {
  return [options, planners](const HouseConfig& house) -> StatusOr<std::unique_ptr<ControlEngine>> {
    auto loop =
        ControlLoop::Create(house, options, planners ? planners(house) : ControlLoopPlanners{});
    if (!loop.ok()) return loop.status();
    return std::unique_ptr<ControlEngine>(new ControlLoopEngine(std::move(loop).value()));
  };
}

}  // namespace heatmpc::service
