#include "tests/support/test_house.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "core/io/house_file.h"

namespace heatmpc::testing {

std::string SourcePath(const std::string& relative) {
  return std::string(HEATMPC_SOURCE_DIR) + "/" + relative;
}

std::string ScenarioDataPath(const std::string& relative) { return SourcePath("data/" + relative); }

const HouseConfig& DefaultHouse() {
  static const HouseConfig house = [] {
    HouseFileResult loaded = LoadHouseFile(SourcePath("houses/bk2020.json"));
    if (!loaded.ok()) {
      for (const FieldProblem& p : loaded.problems) {
        std::fprintf(stderr, "bk2020.json %s: %s\n", p.path.c_str(), p.message.c_str());
      }
      std::abort();
    }
    return loaded.house;
  }();
  return house;
}

HouseConfig DefaultHouseFirstRooms(int rooms) {
  HouseConfig house = DefaultHouse();
  house.rooms.resize(static_cast<size_t>(rooms));
  std::vector<InnerWallConfig> walls;
  for (const InnerWallConfig& w : house.inner_walls) {
    if (house.RoomIndex(w.room_a) >= 0 && house.RoomIndex(w.room_b) >= 0) walls.push_back(w);
  }
  house.inner_walls = walls;
  return house;
}

}  // namespace heatmpc::testing
