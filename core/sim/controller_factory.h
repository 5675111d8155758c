#pragma once
// The controllers `heatmpc simulate` (and later the server) can build by name. This is the
// one place a new controller is registered: add a row to kControllers in
// controller_factory.cc with a factory that builds it from the house.
//
// A factory gets the validated house (HouseConfig, nominal parameters: the controller
// never sees the plant's perturbed ones) and returns a ready Controller, or a Status
// explaining why it cannot be built (e.g. bad controller settings in the house file).
//
// Thread-safety: the registry is immutable; each built controller is used by one thread.

#include <memory>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/control/controller.h"
#include "core/house/house.h"

namespace heatmpc {

using ControllerFactory = StatusOr<std::unique_ptr<Controller>> (*)(const HouseConfig& house);

struct ControllerEntry {
  const char* name;     // as given to --controller
  const char* summary;  // for --help
  ControllerFactory make;
};

// Every controller in this build.
const std::vector<ControllerEntry>& RegisteredControllers();

// Builds a registered controller. A known but absent one ("mpc" before the hierarchy is
// registered) is kUnavailable with a message that says so; an unknown name is
// kNotFound.
StatusOr<std::unique_ptr<Controller>> MakeController(const std::string& name,
                                                     const HouseConfig& house);

}  // namespace heatmpc
