#include "tests/support/test_house.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "core/io/house_file.h"

namespace heatmpc::testing {

std::string SourcePath(const std::string& relative) {
  return std::string(HEATMPC_SOURCE_DIR) + "/" + relative;
}

std::string SharedDataPath(const std::string& relative) {
  const std::string path = std::string(HEATMPC_SHARED_DATA_DIR) + "/" + relative;
  return std::filesystem::exists(path) ? path : std::string();
}

const HouseConfig& DefaultHouse() {
  static const HouseConfig house = [] {
    HouseFileResult loaded = LoadHouseFile(SourcePath("houses/bk2020.json"));
    if (!loaded.ok()) {
      for (const HouseProblem& p : loaded.problems) {
        std::fprintf(stderr, "bk2020.json %s: %s\n", p.path.c_str(), p.message.c_str());
      }
      std::abort();
    }
    return loaded.house;
  }();
  return house;
}

}  // namespace heatmpc::testing
