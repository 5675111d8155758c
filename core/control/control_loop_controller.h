#pragma once
// The MPC hierarchy (ControlLoop) behind the Controller interface the closed-loop
// simulator drives. It owns one ControlLoopState; the server keeps its own state per house
// instead and calls ControlLoop directly.

#include <memory>

#include "core/control/control_loop.h"
#include "core/control/controller.h"

namespace heatmpc {

class ControlLoopController : public Controller {
 public:
  explicit ControlLoopController(std::unique_ptr<ControlLoop> loop) : loop_(std::move(loop)) {}
  std::string name() const override { return "mpc"; }
  double period_s() const override { return loop_->slot_s(); }
  Setpoints Step(int64_t time_s, const Measurement& latest, const Forecasts& forecasts,
                 const std::vector<double>& references_k) override;
  int UpcomingReferencePeriods() const override { return loop_->ReferenceTrajectorySlots(); }
  void SetUpcomingReferences(std::vector<std::vector<double>> trajectory_k) override {
    upcoming_k_ = std::move(trajectory_k);
  }
  void SetGridLimits(std::vector<GridLimitInterval> limits) override {
    grid_limits_ = std::move(limits);
  }
  const ControlLoopState& state() const { return state_; }
  std::vector<std::string> NotFollowing() const override {
    std::vector<std::string> names;
    for (const ActuatorFollowing& a : state_.following.actuators) {
      if (a.not_following) names.push_back(a.actuator);
    }
    return names;
  }
  // An excitation day from start_s (ControlStepInputs::excitation_start_s); none: no day.
  void SetExcitationStart(std::optional<int64_t> start_s) { excitation_start_s_ = start_s; }

 private:
  std::unique_ptr<ControlLoop> loop_;
  ControlLoopState state_;
  bool started_ = false;
  std::vector<std::vector<double>> upcoming_k_;  // for the next Step only
  std::optional<int64_t> excitation_start_s_;
  std::vector<GridLimitInterval> grid_limits_;
};

}  // namespace heatmpc
