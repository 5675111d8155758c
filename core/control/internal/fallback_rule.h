#pragma once
// The rule-based setpoint the hierarchy falls back to when an MPC layer cannot be used
// (docs/closed-loop.md): room thermostats on the valves and a weather-compensated supply
// temperature. Stateless on purpose: it must give a safe answer from whatever is known
// right now, with no history that could itself be corrupt.

#include <vector>

#include "core/control/rule_based_controller.h"
#include "core/house/house.h"

namespace heatmpc {

struct FallbackInputs {
  std::vector<double> room_temperature_k;  // best known value per room (measured or estimated)
  std::vector<double> references_k;        // per room
  double ambient_temperature_k = 0.0;
};

struct FallbackDecision {
  bool heat_demand = false;  // some valve open
  std::vector<bool> valves_open;
  double supply_temperature_k = 0.0;
};

// The baseline's commissioned heating curve (HeatingCurveSupplyK, unfiltered outdoor
// temperature) for the supply; a valve opens when its room is below its reference.
FallbackDecision FallbackRule(const HouseConfig& house, const RuleBasedOptions& curve,
                              const FallbackInputs& inputs);

}  // namespace heatmpc
