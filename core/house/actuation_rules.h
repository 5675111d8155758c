#pragma once
// The rules of the house file's "actuation" section (docs/house-file.md, "actuation";
// docs/installation-profiles.md). Kept apart from ValidateHouse's body so that the section
// has one home; ValidateHouse calls it.
//
// Thread-safety: a free function.

#include <string>
#include <vector>

#include "core/house/house.h"

namespace heatmpc {

// Problems of house.actuation, paths under prefix ("/actuation" in a house file). Needs the
// house's heat pump (the curve's supplies must lie in its supply range) and comfort band
// (a thermostat's shift must exceed band + deadband / 2).
FieldProblems ValidateActuation(const HouseConfig& house, const std::string& prefix);

}  // namespace heatmpc
