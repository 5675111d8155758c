#pragma once
// Did the house follow? (issue 24, item 4; docs/installation.md, "When the house does not
// follow"). Each slot compares what the house reports with what it was commanded for the
// slot just ended, per actuator:
//   - each room's valve (when the house reports valve states) against its command; with
//     room thermostats the thermostat's own valve state against the target's intent;
//   - the supply temperature against its setpoint while the pump runs (the pump's lag is
//     allowed: a mismatch counts only beyond the profile's supply_tolerance_k);
//   - the heat pump's electric power against on/off (running while commanded off, e.g. a
//     pump that ignores its SG-Ready lock or enable relay; idle while commanded on, once
//     heat_pump.min_off_time_s has passed since it was last seen running).
// A mismatch must persist for following.not_following_after_s before the actuator is
// reported not following. For the supply and the heat pump one matching sample clears it.
// A valve's mismatch time adds up over the slots it was told otherwise, and only a move
// clears it: a valve stuck closed agrees with every "closed" command without proving
// anything, so a plan that opens it for 45 minutes at a time, closes it and opens it
// again would otherwise never see it stuck. Samples that do not report an actuator leave
// its judgement as it was (no data is not a mismatch).
//
// Pure functions over plain values; the state is part of ControlLoopState.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/house/house.h"
#include "core/signals/signals.h"

namespace heatmpc {

// One actuator's judgement. Actuator names: "valve:<room id>", "supply", "heat_pump".
struct ActuatorFollowing {
  std::string actuator;
  // Since when the present mismatch lasts (house time); none: it follows.
  std::optional<int64_t> mismatch_since_s;
  bool not_following = false;  // the mismatch lasted not_following_after_s
  // What was seen against what was commanded, e.g. "supply 27.8 C for 90 min, commanded
  // 33.0 C: the pump may be making hot water or defrosting". Empty while it follows.
  std::string reason;
  // Valves: the state the house really has (closed when stuck closed), for the plan.
  std::optional<bool> observed_open;
  // The time told otherwise since mismatch_since_s (supply, heat pump: the whole span;
  // valves: the slots added up), and for valves the time of the last sample that reported
  // it (the slot a mismatch covers runs from it).
  int64_t mismatch_s = 0;
  std::optional<int64_t> last_sample_s;
  // The heat pump: the last sample it was seen running. A pump that stopped by itself (its
  // own curve reached, a low load) rests its minimum off-time before it can start again:
  // idle while told to run is no mismatch until heat_pump.min_off_time_s has passed.
  std::optional<int64_t> last_running_s;
};

struct FollowingState {
  std::vector<ActuatorFollowing> actuators;  // in a fixed order: valves, supply, heat pump
};

// Updates the judgement with the sample m, taken while commanded was in force.
void UpdateFollowing(const HouseConfig& house, const Setpoints& commanded, const Measurement& m,
                     FollowingState* state);

// True when no actuator is judged not following.
bool AllFollowing(const FollowingState& state);

// The valve state the plan should assume for each room: the observed state of a valve that
// does not follow, none for one that does.
std::vector<std::optional<bool>> ValveOverrides(const HouseConfig& house,
                                                const FollowingState& state);

}  // namespace heatmpc
