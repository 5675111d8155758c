#pragma once
// Shared test helpers: the default house, paths to the repository and to ../shared/data.

#include <string>

#include "core/house/house.h"

namespace heatmpc::testing {

// houses/bk2020.json, loaded and validated; aborts the test binary if it does not load.
const HouseConfig& DefaultHouse();
std::string SourcePath(const std::string& relative);
// Path under ../shared/data, or "" when that folder is not present (tests then skip).
std::string SharedDataPath(const std::string& relative);

}  // namespace heatmpc::testing
