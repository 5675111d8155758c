// The house file's "grid_limits" section (docs/house-file.md): weekly lock and cap windows
// in Danish local time, written and read back, every problem named by its JSON pointer.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/io/house_file.h"
#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

using nlohmann::json;

json DefaultJson() { return json::parse(HouseToJson(testing::DefaultHouse())); }

std::string Describe(const HouseFileResult& r) {
  std::string s;
  for (const FieldProblem& p : r.problems) s += p.path + ": " + p.message + "\n";
  return s;
}

bool HasProblem(const HouseFileResult& r, const std::string& path) {
  for (const FieldProblem& p : r.problems) {
    if (p.path == path) return true;
  }
  return false;
}

json Section() {
  return json::parse(R"({
    "max_locks_per_day": 2,
    "windows": [
      {"weekdays": ["mon", "tue", "wed", "thu", "fri"], "start": "17:00", "end": "19:00",
       "kind": "lock"},
      {"start": "22:30", "end": "06:00", "kind": "cap", "electric_power_max_w": 4200}
    ]
  })");
}

TEST(HouseFileGridLimits, AbsentMeansNoneAndIsNotWritten) {
  EXPECT_TRUE(testing::DefaultHouse().grid_limits.windows.empty());
  EXPECT_EQ(testing::DefaultHouse().grid_limits.max_locks_per_day, 3);
  EXPECT_EQ(DefaultJson().count("grid_limits"), 0u) << "old files stay as they were";
}

TEST(HouseFileGridLimits, ReadsWritesAndRoundTrips) {
  json j = DefaultJson();
  j["grid_limits"] = Section();
  HouseFileResult r = ParseHouseJson(j.dump());
  ASSERT_TRUE(r.ok()) << Describe(r);
  const GridLimitsConfig& g = r.house.grid_limits;
  EXPECT_EQ(g.max_locks_per_day, 2);
  ASSERT_EQ(g.windows.size(), 2u);
  EXPECT_EQ(g.windows[0].weekdays, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(g.windows[0].start_minute, 17 * 60);
  EXPECT_EQ(g.windows[0].end_minute, 19 * 60);
  EXPECT_TRUE(g.windows[0].lock);
  EXPECT_TRUE(g.windows[1].weekdays.empty()) << "no weekdays: every day";
  EXPECT_EQ(g.windows[1].start_minute, 22 * 60 + 30);
  EXPECT_FALSE(g.windows[1].lock);
  EXPECT_DOUBLE_EQ(g.windows[1].electric_power_max_w, 4200.0);
  const std::string written = HouseToJson(r.house);
  EXPECT_EQ(json::parse(written)["grid_limits"], Section());
  HouseFileResult again = ParseHouseJson(written);
  ASSERT_TRUE(again.ok()) << Describe(again);
  EXPECT_EQ(HouseToJson(again.house), written);
}

TEST(HouseFileGridLimits, EveryProblemIsNamedByItsPointer) {
  json j = DefaultJson();
  j["grid_limits"] = Section();
  json& w = j["grid_limits"]["windows"];
  w[0]["start"] = "7:00";                                                 // not HH:MM
  w[0]["weekdays"][1] = "tuesday";                                        // not a weekday name
  w[1]["end"] = "24:00";                                                  // out of range
  w[1]["electric_power_max_w"] = 0;                                       // a cap of 0 W is a lock
  w.push_back({{"start", "08:00"}, {"end", "08:00"}, {"kind", "lock"}});  // empty
  w.push_back({{"start", "09:00"}, {"end", "10:00"}, {"kind", "block"}});
  w.push_back(
      {{"start", "09:00"}, {"end", "10:00"}, {"kind", "lock"}, {"electric_power_max_w", 4200}});
  w.push_back({{"start", "11:00"}, {"kind", "cap"}});
  HouseFileResult r = ParseHouseJson(j.dump());
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(HasProblem(r, "/grid_limits/windows/0/start")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/grid_limits/windows/0/weekdays/1")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/grid_limits/windows/1/end")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/grid_limits/windows/3/kind")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/grid_limits/windows/4/electric_power_max_w")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/grid_limits/windows/5/end")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/grid_limits/windows/5/electric_power_max_w")) << Describe(r);

  // Value rules once the syntax is right.
  j["grid_limits"] = Section();
  j["grid_limits"]["windows"][1]["electric_power_max_w"] = 0;
  j["grid_limits"]["windows"].push_back({{"start", "08:00"}, {"end", "08:00"}, {"kind", "lock"}});
  j["grid_limits"]["windows"].push_back(
      {{"weekdays", {"mon"}}, {"start", "06:00"}, {"end", "07:00"}, {"kind", "lock"}});
  j["grid_limits"]["max_locks_per_day"] = 30;
  r = ParseHouseJson(j.dump());
  EXPECT_TRUE(HasProblem(r, "/grid_limits/windows/1/electric_power_max_w")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/grid_limits/windows/2/end")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/grid_limits/max_locks_per_day")) << Describe(r);
  // Three locks on Mondays with two allowed: the one that goes over is blamed.
  j["grid_limits"] = Section();
  j["grid_limits"]["windows"].push_back(
      {{"weekdays", {"mon", "sat"}}, {"start", "06:00"}, {"end", "07:00"}, {"kind", "lock"}});
  j["grid_limits"]["windows"].push_back(
      {{"weekdays", {"mon"}}, {"start", "12:00"}, {"end", "13:00"}, {"kind", "lock"}});
  r = ParseHouseJson(j.dump());
  ASSERT_EQ(r.problems.size(), 1u) << Describe(r);
  EXPECT_EQ(r.problems[0].path, "/grid_limits/windows/3");
  EXPECT_NE(r.problems[0].message.find("max_locks_per_day = 2"), std::string::npos);
}

}  // namespace
}  // namespace heatmpc
