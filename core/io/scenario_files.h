#pragma once
// The named scenarios of `heatmpc simulate`, built from the synthetic generator and, where
// they need real data, from files under a data folder (data/ in the repository,
// <share>/data when installed, or any folder with that layout; data/README.md lists
// the files, their provenance and time conventions). A missing folder or file is a
// NotFound error naming it: a scenario never quietly runs on other data.
//
// - "synthetic": the generated Danish winter (core/scenario/synthetic_winter.h), every
//   room at the house's default reference.
// - "thesis": thesis section 10.3: 28 days from 1 January, every room 20 C for 14 days
//   then 22 C. The thesis's 2018 weather is not available: the weather is the Copenhagen
//   IWEC typical year (EPW, its January is January 1984) mapped onto 2021 and the prices
//   are DK2 spot prices from 1 January 2021 (the thesis used 2021 prices too).
// - "dtu-2021-01": measured weather at DTU Lyngby, January 2021 (hourly, gaps up to 6 h
//   filled linearly) and DK2 spot prices, days 1-27 (the weather file ends on the 28th),
//   every room at the house's default reference.
// - "dtu-2024-12": measured weather at DTU Lyngby and DK2 spot prices, 2-29 December 2024
//   (28 days), every room at the house's default reference.
//
// Thread-safety: free functions.

#include <string>

#include "core/common/status.h"
#include "core/house/house.h"
#include "core/scenario/scenario.h"

namespace heatmpc {

struct ScenarioRequest {
  std::string name = "synthetic";
  int days = 0;                 // 0: the scenario's own length (28 or 27 days)
  uint64_t seed = 1;            // synthetic data
  std::string shared_data_dir;  // the data folder (data/README.md); required but for synthetic
};

StatusOr<Scenario> BuildScenario(const ScenarioRequest& request, const HouseConfig& house);

}  // namespace heatmpc
