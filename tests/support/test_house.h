#pragma once
// Shared test helpers: the default house and paths into the repository.

#include <string>

#include "core/house/house.h"

namespace heatmpc::testing {

// houses/bk2020.json, loaded and validated; aborts the test binary if it does not load.
const HouseConfig& DefaultHouse();
// The default house's first `rooms` rooms and the inner walls between them: small houses for
// tests that fit or simulate many times.
HouseConfig DefaultHouseFirstRooms(int rooms);
std::string SourcePath(const std::string& relative);
// Path under the repository's data/ (the scenario data sets, data/README.md).
std::string ScenarioDataPath(const std::string& relative);

}  // namespace heatmpc::testing
