#include "core/sim/controller_factory.h"

#include "core/control/rule_based_controller.h"

namespace heatmpc {
namespace {

StatusOr<std::unique_ptr<Controller>> MakeRuleBased(const HouseConfig& house) {
  RuleBasedOptions options = RuleBasedOptions::CommissionedFor(house);
  if (std::string problem = options.Validate(); !problem.empty()) {
    return InvalidArgument("rule-based controller: " + problem);
  }
  return std::unique_ptr<Controller>(std::make_unique<RuleBasedController>(house, options));
}

}  // namespace

const std::vector<ControllerEntry>& RegisteredControllers() {
  static const std::vector<ControllerEntry> kControllers = {
      {"rbc", "rule-based baseline: thermostats, heating curve, anti-short-cycling", MakeRuleBased},
      // The MPC hierarchy registers here, e.g.
      //   {"mpc", "hierarchical MPC (EKF, KF, flex MPC, comfort MPC)", MakeControlLoop},
      // where MakeControlLoop(house) returns the ControlLoop as a Controller.
  };
  return kControllers;
}

StatusOr<std::unique_ptr<Controller>> MakeController(const std::string& name,
                                                     const HouseConfig& house) {
  for (const ControllerEntry& entry : RegisteredControllers()) {
    if (name == entry.name) return entry.make(house);
  }
  if (name == "mpc") {
    return Unavailable(
        "the MPC controller (ControlLoop) is not in this build: it has not been registered "
        "in core/sim/controller_factory.cc yet");
  }
  return NotFound("unknown controller '" + name + "'");
}

}  // namespace heatmpc
