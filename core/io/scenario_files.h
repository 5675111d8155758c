#pragma once
// The named scenarios of `heatmpc simulate`, built from the synthetic generator and, where
// they need real data, from files under a shared data folder (../shared/data by default;
// see /work/shared/data/README.md for the files and their time conventions).
//
// - "synthetic": the generated Danish winter (core/scenario/synthetic_winter.h), every
//   room at the house's default reference.
// - "thesis": thesis section 10.3: 28 days from 1 January, every room 20 C for 14 days
//   then 22 C. The thesis's 2018 weather is not available: with the data folder present
//   the weather is the Copenhagen IWEC typical year (EPW, its January is January 1984)
//   mapped onto 2021 and the prices are DK2 spot prices from 1 January 2021 (the thesis
//   used 2021 prices too); without it, both come from the synthetic winter. The
//   scenario's description says which.
// - "dtu-2021-01": measured weather at DTU Lyngby, January 2021 (hourly, gaps up to 6 h
//   filled linearly) and DK2 spot prices, days 1-27 (the weather file ends on the 28th),
//   every room at the house's default reference.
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
  std::string shared_data_dir;  // folder holding the README's data sets
};

StatusOr<Scenario> BuildScenario(const ScenarioRequest& request, const HouseConfig& house);

}  // namespace heatmpc
