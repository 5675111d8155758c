#include "core/control/control_loop_controller.h"

namespace heatmpc {

Setpoints ControlLoopController::Step(int64_t time_s, const Measurement& latest,
                                      const Forecasts& forecasts,
                                      const std::vector<double>& references_k) {
  if (!started_) {
    state_ = loop_->InitialState(time_s);
    started_ = true;
  }
  ControlStepInputs in{.time_s = time_s,
                       .measurement = latest,
                       .forecasts = forecasts,
                       .references_k = references_k,
                       .reference_trajectory_k = std::move(upcoming_k_),
                       .excitation_start_s = excitation_start_s_,
                       .grid_limits = grid_limits_,
                       .tariffs = std::nullopt};
  upcoming_k_.clear();
  StatusOr<ControlStepResult> result = loop_->Step(in, &state_);
  if (result.ok()) return result->setpoints;
  // The loop refuses only malformed calls or a repeated slot; the house still needs an
  // instruction, so repeat the last one, marked as a fallback with the reason.
  Setpoints s = state_.last_setpoints;
  s.source = SetpointSource::kFallback;
  s.reason = "control step refused: " + result.status().message();
  return s;
}

}  // namespace heatmpc
