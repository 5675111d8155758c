#pragma once
// The closed-loop comparison of installation profiles (docs/installation-profiles.md): the
// same MPC hierarchy, plant, weather, prices and seeds, once per actuation profile, the
// plant executing each profile's commands on its simulated hardware (plant.h).
//
// Thread-safety: free functions.

#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/house/house.h"
#include "core/scenario/scenario.h"
#include "core/sim/closed_loop.h"

namespace heatmpc {

// The pump's own heating curve as an installer commissions it: the rule-based baseline's
// curve (RuleBasedOptions::CommissionedFor, from the design heat loss) at the default
// reference, without room influence, sampled at -12, -5, 0, 5, 10 and 15 C outdoors and
// clamped into the pump's supply range.
std::vector<HeatingCurvePoint> CommissionedHeatingCurve(const HouseConfig& house);

// house.actuation for a profile pair with the commissioned curve and the section's
// defaults (offset -10..10 K in 1 K steps; SG-Ready boosts 3 and 6 K, lock allowed;
// thermostats with shift 3 K, deadband 0.5 K).
ActuationConfig CommissionedActuation(const HouseConfig& house, HeatPumpActuation heat_pump,
                                      ValveActuation valves);

struct ProfileCase {
  std::string name;  // "supply_setpoint", ..., "room_thermostats"
  ActuationConfig actuation;
};
// supply_setpoint (the reference), heating_curve_offset, sg_ready, enable_relay (all with
// relays) and room_thermostats (with supply_setpoint).
std::vector<ProfileCase> StandardProfileCases(const HouseConfig& house);

struct ProfileRun {
  std::string name;
  ClosedLoopResult result;
};
// Runs the "mpc" controller for each case on house with that case's actuation.
StatusOr<std::vector<ProfileRun>> CompareActuationProfiles(const HouseConfig& house,
                                                           const Scenario& scenario,
                                                           const std::vector<ProfileCase>& cases,
                                                           const ClosedLoopOptions& options);

}  // namespace heatmpc
