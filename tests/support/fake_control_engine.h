#pragma once
// A ControlEngine for unit tests of the API layer: a thermostat (valve open when the
// measured room is below its reference), supply 30 C, state encoded as "last_step_s
// heat_pump_on", no solvers. Counts steps so tests can see which requests stepped.

#include <atomic>
#include <functional>

#include "core/common/time.h"
#include "service/control_engine.h"

namespace heatmpc::testing {

class FakeControlEngine : public service::ControlEngine {
 public:
  explicit FakeControlEngine(const HouseConfig& house) : house_(house) {}
  double slot_s() const override { return 900.0; }
  int64_t SlotStart(int64_t time_s) const override { return FloorToMultiple(time_s, 900); }
  ControlLoopState InitialState(int64_t time_s) const override;
  StatusOr<ControlStepResult> Step(const ControlStepInputs& inputs,
                                   ControlLoopState* state) const override;
  // Fail-safe: every valve closed, heat pump off, source fallback with the reason.
  StatusOr<ControlStepResult> FailSafeStep(const ControlStepInputs& inputs, ControlLoopState* state,
                                           const std::string& reason) const override;
  std::vector<RoomEstimate> Estimates(const ControlLoopState& state) const override;
  bool Fits(const ControlLoopState& state) const override {
    return state.last_setpoints.valves_open.size() == house_.rooms.size();
  }
  std::string Encode(const ControlLoopState& state) const override;
  StatusOr<ControlLoopState> Decode(const std::string& text) const override;

  static std::atomic<int> steps;
  // Steps of houses with this id throw std::length_error (the barrier test); empty: none.
  static inline std::string throw_for_house;
  // The inputs of the last Step (what the service handed the engine).
  static inline ControlStepInputs last_inputs;
  // FailSafeStep throws too (the last line of defence fails).
  static inline std::atomic<bool> fail_safe_throws{false};
  // Called at the start of every Step, on the worker thread (a test holds a solve there).
  static inline std::function<void()> on_step;

 private:
  HouseConfig house_;
};

service::ControlEngineFactory FakeControlEngineFactory();

}  // namespace heatmpc::testing
