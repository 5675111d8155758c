#pragma once
// Shared test helpers: the default house and paths into the repository.

#include <string>

#include "core/house/house.h"

namespace heatmpc::testing {

// houses/bk2020.json, loaded and validated; aborts the test binary if it does not load.
const HouseConfig& DefaultHouse();
std::string SourcePath(const std::string& relative);
// Path under the repository's data/ (the scenario data sets, data/README.md).
std::string ScenarioDataPath(const std::string& relative);

}  // namespace heatmpc::testing
