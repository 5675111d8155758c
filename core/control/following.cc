#include "core/control/following.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/common/units.h"
#include "core/control/actuation.h"

namespace heatmpc {
namespace {

std::string Minutes(int64_t s) { return std::to_string(std::max<int64_t>(0, s) / 60) + " min"; }

std::string Celsius(double k) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f C", k - kZeroCelsiusInKelvin);
  return text;
}

// Starts, continues or clears a mismatch at time t; what says what is wrong without the
// duration ("valve of room 0.7 closed", ...), why what may cause it.
void Judge(ActuatorFollowing* a, bool mismatch, int64_t t, double after_s, const std::string& what,
           const std::string& commanded, const std::string& why) {
  if (!mismatch) {
    a->mismatch_since_s.reset();
    a->not_following = false;
    a->reason.clear();
    a->observed_open.reset();
    a->mismatch_s = 0;
    return;
  }
  if (!a->mismatch_since_s) a->mismatch_since_s = t;
  const int64_t lasted_s = t - *a->mismatch_since_s;
  a->mismatch_s = lasted_s;
  a->not_following = static_cast<double>(lasted_s) >= after_s;
  a->reason = what + " for " + Minutes(lasted_s) + ", commanded " + commanded;
  if (!why.empty()) a->reason += ": " + why;
}

const char* HeatPumpCommandText(const HouseConfig& house, const Setpoints& sp) {
  switch (house.actuation.heat_pump) {
    case HeatPumpActuation::kSgReady:
      return sp.heat_pump_on ? "on (SG-Ready)" : "off (SG-Ready state 1)";
    case HeatPumpActuation::kEnableRelay:
      return sp.heat_pump_on ? "on (enable relay on)" : "off (enable relay off)";
    case HeatPumpActuation::kHeatingCurveOffset:
    case HeatPumpActuation::kSupplySetpoint:
      break;
  }
  return sp.heat_pump_on ? "on" : "off";
}

}  // namespace

void UpdateFollowing(const HouseConfig& house, const Setpoints& commanded, const Measurement& m,
                     FollowingState* state) {
  const int rooms = static_cast<int>(house.rooms.size());
  const size_t actuators = static_cast<size_t>(rooms) + 2;
  if (state->actuators.size() != actuators) {
    state->actuators.assign(actuators, ActuatorFollowing());
    for (int i = 0; i < rooms; ++i) state->actuators[i].actuator = "valve:" + house.rooms[i].id;
    state->actuators[rooms].actuator = "supply";
    state->actuators[rooms + 1].actuator = "heat_pump";
  }
  const FollowingConfig& cfg = house.actuation.following;
  const int64_t t = m.time_s;
  const bool thermostats = house.actuation.valves == ValveActuation::kRoomThermostats;

  // Valves: only where the house reports the state and a command exists.
  for (int i = 0; i < rooms; ++i) {
    if (i >= static_cast<int>(m.valves_open.size()) || !m.valves_open[i].has_value()) continue;
    if (i >= static_cast<int>(commanded.valves_open.size())) continue;
    const bool want = commanded.valves_open[i];
    const bool open = *m.valves_open[i];
    ActuatorFollowing* a = &state->actuators[i];
    const std::string who = thermostats
                                ? "room thermostat of " + house.rooms[i].id + " keeps its valve"
                                : "valve of room " + house.rooms[i].id;
    std::string command = want ? "open" : "closed";
    if (thermostats && i < static_cast<int>(commanded.actuation.thermostat_target_k.size())) {
      command += " (target " + Celsius(commanded.actuation.thermostat_target_k[i]) + ")";
    }
    const std::string why =
        thermostats ? "check the thermostat's mode and that it takes targets from heatmpc"
                    : "it may be stuck, or its relay not wired to this circuit";
    const std::optional<int64_t> previous_s = a->last_sample_s;
    a->last_sample_s = t;
    if (open != want) {
      // Told otherwise over the slot since the previous sample (none at the first).
      if (!a->mismatch_since_s) {
        a->mismatch_since_s = t;
        a->mismatch_s = 0;
      } else if (previous_s && t > *previous_s) {
        a->mismatch_s += t - *previous_s;
      }
      a->observed_open = open;
      a->not_following = static_cast<double>(a->mismatch_s) >= cfg.not_following_after_s;
      const int64_t span_s = t - *a->mismatch_since_s;
      a->reason = who + (open ? " open" : " closed") + " for " + Minutes(a->mismatch_s) +
                  (span_s > a->mismatch_s ? " of the last " + Minutes(span_s) : std::string()) +
                  ", commanded " + command + ": " + why;
      continue;
    }
    // It agrees. A move away from the state it was seen in while mismatched shows it
    // works: that clears it. Agreeing because the command came round to the state it is in
    // proves nothing, so the time told otherwise is kept (and a valve judged not following
    // stays so: else the judgement would flip every time the plan, taking it as it is,
    // gives in).
    if (!a->observed_open || open != *a->observed_open) {
      a->mismatch_since_s.reset();
      a->mismatch_s = 0;
      a->not_following = false;
      a->reason.clear();
      a->observed_open.reset();
    } else if (a->not_following) {
      a->reason = who + (open ? " open" : " closed") + " for " +
                  Minutes(t - a->mismatch_since_s.value_or(t)) +
                  ", whatever it is commanded: " + why;
    }
  }

  // Heat pump on/off from its electric power.
  std::optional<bool> running;
  if (m.heat_pump_electric_power_w) {
    running = *m.heat_pump_electric_power_w > house.operation.heat_pump_on_threshold_w;
  }
  const bool own_decision = house.actuation.heat_pump == HeatPumpActuation::kSgReady &&
                            commanded.actuation.sg_ready_state.value_or(0) == 2;
  if (running) {
    ActuatorFollowing* a = &state->actuators[rooms + 1];
    // A pump that stopped by itself rests its minimum off-time (the plant's own protection,
    // which no command overrides): idle while told to run is expected until it has passed.
    const bool resting =
        !*running && a->last_running_s &&
        static_cast<double>(t - *a->last_running_s) < house.heat_pump.min_off_time_s;
    if (*running) a->last_running_s = t;
    // In SG-Ready's normal state the pump decides by itself whether to run.
    const bool mismatch =
        own_decision ? false
                     : *running != commanded.heat_pump_on && !(commanded.heat_pump_on && resting);
    char power[48];
    std::snprintf(power, sizeof power, "heat pump %s (%.0f W)", *running ? "runs" : "idle",
                  *m.heat_pump_electric_power_w);
    const char* why = *running ? "it may ignore its lock or enable input"
                               : "it may be locked by the utility, in its own off-time, "
                                 "defrosting or making hot water";
    Judge(a, mismatch, t, cfg.not_following_after_s, power, HeatPumpCommandText(house, commanded),
          why);
  }

  // Supply temperature, only while the pump runs and was commanded on.
  if (m.supply_temperature_k && running) {
    ActuatorFollowing* a = &state->actuators[rooms];
    const bool judged = *running && commanded.heat_pump_on && !own_decision;
    const double error_k = *m.supply_temperature_k - commanded.supply_temperature_k;
    double tolerance_k = cfg.supply_tolerance_k;
    std::string why = error_k < 0.0
                          ? "the pump may be making hot water, defrosting or at its power limit"
                          : "the pump may not take the command (check the actuation profile)";
    // SG-Ready's states 3 and 4 raise the pump's own curve by their boost, which may be no
    // more than the tolerance (3 K by default): a pump that ignores the relays and stays on
    // its curve would then never be judged. A supply nearer the plain curve than the
    // boosted one is not following; below kDiscerningBoostK of boost the two cannot be
    // told apart from sensor noise and the tolerance alone decides.
    constexpr double kDiscerningBoostK = 1.0;
    const int sg_state = commanded.actuation.sg_ready_state.value_or(0);
    if (house.actuation.heat_pump == HeatPumpActuation::kSgReady &&
        (sg_state == 3 || sg_state == 4) && m.outdoor_temperature_k) {
      const double curve_k = SgReadySupplyK(house, 2, *m.outdoor_temperature_k);
      const double boost_k = commanded.supply_temperature_k - curve_k;
      if (boost_k >= kDiscerningBoostK) {
        tolerance_k = std::min(tolerance_k, 0.5 * boost_k);
        if (error_k < 0.0) {
          why = "the pump may ignore its SG-Ready relays (its own curve gives " + Celsius(curve_k) +
                ") or be making hot water or defrosting";
        }
      }
    }
    const bool mismatch = judged && std::abs(error_k) > tolerance_k;
    Judge(a, mismatch, t, cfg.not_following_after_s, "supply " + Celsius(*m.supply_temperature_k),
          Celsius(commanded.supply_temperature_k), why);
  }
}

bool AllFollowing(const FollowingState& state) {
  return std::none_of(state.actuators.begin(), state.actuators.end(),
                      [](const ActuatorFollowing& a) { return a.not_following; });
}

std::vector<std::optional<bool>> ValveOverrides(const HouseConfig& house,
                                                const FollowingState& state) {
  std::vector<std::optional<bool>> overrides(house.rooms.size());
  for (size_t i = 0; i < house.rooms.size() && i < state.actuators.size(); ++i) {
    const ActuatorFollowing& a = state.actuators[i];
    if (a.not_following && a.observed_open) overrides[i] = a.observed_open;
  }
  return overrides;
}

}  // namespace heatmpc
