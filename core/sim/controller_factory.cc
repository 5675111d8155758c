#include "core/sim/controller_factory.h"

#include "core/control/control_loop_controller.h"
#include "core/control/rule_based_controller.h"

namespace heatmpc {
namespace {

StatusOr<std::unique_ptr<Controller>> MakeRuleBased(const HouseConfig& house) {
  RuleBasedOptions options = RuleBasedOptions::CommissionedFor(house);
  if (Status s = ProblemsStatus("rule-based controller", options.Validate()); !s.ok()) return s;
  return std::unique_ptr<Controller>(std::make_unique<RuleBasedController>(house, options));
}

StatusOr<std::unique_ptr<Controller>> MakeControlLoop(const HouseConfig& house) {
  StatusOr<std::unique_ptr<ControlLoop>> loop = ControlLoop::Create(house);
  if (!loop.ok()) return loop.status();
  return std::unique_ptr<Controller>(
      std::make_unique<ControlLoopController>(std::move(loop).value()));
}

}  // namespace

const std::vector<ControllerEntry>& RegisteredControllers() {
  static const std::vector<ControllerEntry> kControllers = {
      {"rbc", "rule-based baseline: thermostats, heating curve, anti-short-cycling", MakeRuleBased},
      {"mpc", "hierarchical MPC: EKF + comfort MPC every 15 min, KF + flex MPC hourly",
       MakeControlLoop},
  };
  return kControllers;
}

StatusOr<std::unique_ptr<Controller>> MakeController(const std::string& name,
                                                     const HouseConfig& house) {
  for (const ControllerEntry& entry : RegisteredControllers()) {
    if (name == entry.name) return entry.make(house);
  }
  return NotFound("unknown controller '" + name + "'");
}

}  // namespace heatmpc
