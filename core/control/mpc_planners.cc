// Adapters from the concrete MPCs to the planner interfaces ControlLoop uses.
#include <memory>

#include "core/control/planners.h"
#include "core/house/house.h"

namespace heatmpc {

// The flex and comfort MPCs are connected here as they land; until then ControlLoop
// reports "the MPC layers are not part of this build" and uses its fallback rule.
std::unique_ptr<FlexPlanner> MakeFlexPlanner(const HouseConfig&) { return nullptr; }
std::unique_ptr<ComfortPlanner> MakeComfortPlanner(const HouseConfig&) { return nullptr; }

}  // namespace heatmpc
