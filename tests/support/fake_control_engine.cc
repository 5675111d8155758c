#include "tests/support/fake_control_engine.h"

#include <cstdio>
#include <stdexcept>

namespace heatmpc::testing {

std::atomic<int> FakeControlEngine::steps{0};

ControlLoopState FakeControlEngine::InitialState(int64_t time_s) const {
  ControlLoopState state;
  state.last_setpoints.time_s = time_s;
  state.last_setpoints.valid_until_s = time_s;
  state.last_setpoints.valves_open.assign(house_.rooms.size(), false);
  state.last_setpoints.supply_temperature_k = 293.15;
  return state;
}

StatusOr<ControlStepResult> FakeControlEngine::Step(const ControlStepInputs& in,
                                                    ControlLoopState* state) const {
  if (on_step) on_step();
  const int64_t slot_s = SlotStart(in.time_s);
  if (state->last_step_s != 0 && slot_s <= state->last_step_s) {
    return FailedPrecondition("slot already stepped");
  }
  if (!throw_for_house.empty() && house_.id == throw_for_house) {
    throw std::length_error("vector<bool>::_M_fill_insert");
  }
  ++steps;
  last_inputs = in;
  ControlStepResult r;
  Setpoints& sp = r.setpoints;
  sp.time_s = slot_s;
  sp.valid_until_s = slot_s + 900;
  sp.source = SetpointSource::kFallback;
  sp.reason = "fake engine";
  sp.supply_temperature_k = 303.15;
  for (size_t i = 0; i < house_.rooms.size(); ++i) {
    const auto& t = i < in.measurement.room_temperature_k.size()
                        ? in.measurement.room_temperature_k[i]
                        : std::nullopt;
    sp.valves_open.push_back(t && *t < in.references_k[i]);
    r.estimates.push_back({t.value_or(293.15), 296.0, 0.5});
  }
  sp.heat_pump_on = true;
  state->last_step_s = slot_s;
  state->heat_pump_on = true;
  state->last_setpoints = sp;
  state->ekf.time_s = slot_s;
  return r;
}

StatusOr<ControlStepResult> FakeControlEngine::FailSafeStep(const ControlStepInputs& in,
                                                            ControlLoopState* state,
                                                            const std::string& reason) const {
  if (fail_safe_throws) throw std::runtime_error("fail-safe broken too");
  const int64_t slot_s = SlotStart(in.time_s);
  if (state->last_step_s != 0 && slot_s <= state->last_step_s) {
    return FailedPrecondition("slot already stepped");
  }
  ControlStepResult r;
  Setpoints& sp = r.setpoints;
  sp.time_s = slot_s;
  sp.valid_until_s = slot_s + 900;
  sp.source = SetpointSource::kFallback;
  sp.reason = "control step failed: " + reason;
  sp.supply_temperature_k = 293.15;
  sp.valves_open.assign(house_.rooms.size(), false);
  r.estimates = Estimates(*state);
  state->last_step_s = slot_s;
  state->heat_pump_on = false;
  state->last_setpoints = sp;
  return r;
}

std::vector<RoomEstimate> FakeControlEngine::Estimates(const ControlLoopState&) const {
  return std::vector<RoomEstimate>(house_.rooms.size(), {293.15, 296.0, 1.0});
}

std::string FakeControlEngine::Encode(const ControlLoopState& state) const {
  std::string valves;
  for (bool v : state.last_setpoints.valves_open) valves += v ? '1' : '0';
  return std::to_string(state.last_step_s) + " " + (state.heat_pump_on ? "1" : "0") + " " + valves;
}

StatusOr<ControlLoopState> FakeControlEngine::Decode(const std::string& text) const {
  long long last = 0;
  int on = 0;
  char valves[64] = {0};
  if (std::sscanf(text.c_str(), "%lld %d %63s", &last, &on, valves) < 2) {
    return InvalidArgument("bad fake state");
  }
  ControlLoopState state = InitialState(last);
  state.last_step_s = last;
  state.heat_pump_on = on != 0;
  state.last_setpoints.time_s = last;
  state.last_setpoints.valid_until_s = last + 900;
  state.last_setpoints.source = SetpointSource::kFallback;
  for (size_t i = 0; i < state.last_setpoints.valves_open.size() && valves[i]; ++i) {
    state.last_setpoints.valves_open[i] = valves[i] == '1';
  }
  return state;
}

service::ControlEngineFactory FakeControlEngineFactory() {
  return [](const HouseConfig& house) -> StatusOr<std::unique_ptr<service::ControlEngine>> {
    return std::unique_ptr<service::ControlEngine>(new FakeControlEngine(house));
  };
}

}  // namespace heatmpc::testing
