#include "core/io/house_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/test_house.h"

namespace heatmpc {
namespace {

using nlohmann::json;

json DefaultJson() { return json::parse(HouseToJson(testing::DefaultHouse())); }

bool HasProblem(const HouseFileResult& r, const std::string& path) {
  for (const FieldProblem& p : r.problems) {
    if (p.path == path) return true;
  }
  return false;
}

std::string Describe(const HouseFileResult& r) {
  std::string s;
  for (const FieldProblem& p : r.problems) s += p.path + ": " + p.message + "\n";
  return s;
}

TEST(HouseFile, DefaultHouseLoadsWithThesisParameters) {
  HouseFileResult r = LoadHouseFile(testing::SourcePath("houses/bk2020.json"));
  ASSERT_TRUE(r.ok()) << Describe(r);
  const HouseConfig& h = r.house;
  EXPECT_EQ(h.id, "default");
  ASSERT_EQ(h.rooms.size(), 11u);
  // Table 3.3, room 0.1 (docs/model-notes.md gives the column order).
  EXPECT_DOUBLE_EQ(h.rooms[0].floor_capacity_j_per_k, 1.68e7);
  EXPECT_DOUBLE_EQ(h.rooms[0].air_capacity_j_per_k, 1.59e4);
  EXPECT_DOUBLE_EQ(h.rooms[0].solar_gain_w, 333.0);
  EXPECT_DOUBLE_EQ(h.rooms[0].floor_conductance_w_per_k, 188.0);
  EXPECT_DOUBLE_EQ(h.rooms[0].ambient_conductance_w_per_k, 3.83);
  EXPECT_DOUBLE_EQ(h.rooms[0].floor_bias, 0.606);
  EXPECT_DOUBLE_EQ(h.rooms[7].nominal_flow_kg_per_s, 0.0324);  // Table 3.1, room 1.1
  EXPECT_EQ(h.rooms[7].circuits, 3);
  EXPECT_DOUBLE_EQ(h.rooms[8].return_factor, 0.9778);              // Table 3.5, a_1,2
  EXPECT_DOUBLE_EQ(h.single_zone.floor_capacity_j_per_k, 9.05e7);  // Table 4.1
  EXPECT_DOUBLE_EQ(h.heat_pump.c2_per_w, -4.245e-5);               // Table 4.2
  // Area split per floor (docs/model-notes.md): totals 129 m2 and 101 m2.
  double ground = 0, first = 0;
  for (const RoomConfig& room : h.rooms) (room.floor == 0 ? ground : first) += room.floor_area_m2;
  EXPECT_NEAR(ground, 129.0, 0.01);
  EXPECT_NEAR(first, 101.0, 0.01);
}

TEST(HouseFile, RoundTripsThroughJson) {
  HouseFileResult r = ParseHouseJson(HouseToJson(testing::DefaultHouse()));
  ASSERT_TRUE(r.ok()) << Describe(r);
  EXPECT_EQ(HouseToJson(r.house), HouseToJson(testing::DefaultHouse()));
}

// Every value of a source file comes back from the writer at the same place: comparing the
// writer with itself would pass a field that the writer drops.
void ExpectSourceFieldsWritten(const json& source, const json& written, const std::string& at) {
  if (source.is_object()) {
    ASSERT_TRUE(written.is_object()) << at;
    for (const auto& [key, value] : source.items()) {
      if (key.rfind("_", 0) == 0) continue;  // "_comment" and the like: not read
      ASSERT_TRUE(written.contains(key)) << "the writer drops " << at << "/" << key;
      ExpectSourceFieldsWritten(value, written[key], at + "/" + key);
    }
  } else if (source.is_array()) {
    ASSERT_TRUE(written.is_array()) << at;
    ASSERT_EQ(source.size(), written.size()) << at;
    for (size_t i = 0; i < source.size(); ++i) {
      ExpectSourceFieldsWritten(source[i], written[i], at + "/" + std::to_string(i));
    }
  } else if (source.is_number()) {
    ASSERT_TRUE(written.is_number()) << at;
    EXPECT_DOUBLE_EQ(source.get<double>(), written.get<double>()) << at;
  } else {
    EXPECT_EQ(source, written) << at;
  }
}

TEST(HouseFile, TheWriterKeepsEveryFieldOfTheSourceFiles) {
  for (const char* name : {"houses/bk2020.json"}) {
    const std::string path = testing::SourcePath(name);
    std::ifstream in(path);
    ASSERT_TRUE(in) << path;
    const json source = json::parse(in);
    HouseFileResult r = LoadHouseFile(path);
    ASSERT_TRUE(r.ok()) << Describe(r);
    ExpectSourceFieldsWritten(source, json::parse(HouseToJson(r.house)), "");
  }
}

TEST(HouseFile, ReportsEveryProblemByJsonPointer) {
  json j = DefaultJson();
  j["rooms"][3]["floor_capacity_j_per_k"] = -5.0;
  j["rooms"][4]["air_capacity_j_per_k"] = 0.0;
  j["inner_walls"][2]["rooms"][1] = "9.9";
  j["heat_pump"]["electric_power_min_w"] = 2000.0;
  HouseFileResult r = ParseHouseJson(j.dump());
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(HasProblem(r, "/rooms/3/floor_capacity_j_per_k")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/rooms/4/air_capacity_j_per_k")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/inner_walls/2/rooms/1")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/heat_pump/electric_power_min_w")) << Describe(r);
  // Never half-loaded.
  EXPECT_TRUE(r.house.rooms.empty());
}

TEST(HouseFile, RejectsDuplicateIdsAndSelfJoinedWalls) {
  json j = DefaultJson();
  j["rooms"][1]["id"] = "0.1";
  j["inner_walls"][5]["id"] = 1;
  j["inner_walls"][6]["rooms"] = json::array({"0.4", "0.4"});
  HouseFileResult r = ParseHouseJson(j.dump());
  EXPECT_TRUE(HasProblem(r, "/rooms/1/id")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/inner_walls/5/id")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/inner_walls/6/rooms")) << Describe(r);
}

TEST(HouseFile, RejectsWrongTypesMissingFieldsAndUnknownKeys) {
  json j = DefaultJson();
  j["rooms"][0]["floor_area_m2"] = "57";
  j["rooms"][1].erase("floor_bias");
  j["rooms"][2]["colour"] = "red";
  j["heat_pump"]["k0"] = 1.0;  // typo for k0_w
  j["_note"] = "comments are allowed";
  HouseFileResult r = ParseHouseJson(j.dump());
  EXPECT_TRUE(HasProblem(r, "/rooms/0/floor_area_m2")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/rooms/1/floor_bias")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/rooms/2/colour")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/heat_pump/k0")) << Describe(r);
  EXPECT_FALSE(HasProblem(r, "/_note"));
}

TEST(HouseFile, RejectsMalformedJsonAndNonObjects) {
  EXPECT_FALSE(ParseHouseJson("{\"id\": ").ok());
  EXPECT_FALSE(ParseHouseJson("[1, 2]").ok());
  EXPECT_FALSE(ParseHouseJson("").ok());
  HouseFileResult missing = LoadHouseFile("/nonexistent/house.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.problems[0].message.find("cannot read"), std::string::npos);
}

TEST(HouseFile, ANumberBeyondDoubleIsAProblemNotACrash) {
  // What `heatmpc serve --house FILE` reads goes through no other check first.
  std::string text = HouseToJson(testing::DefaultHouse());
  text.replace(text.find("4182"), 4, "4182e400");
  HouseFileResult result = ParseHouseJson(text);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.problems[0].message.find("malformed JSON"), std::string::npos);
  ForecastSourcesConfig config;
  EXPECT_FALSE(ParseForecastSourcesJson(R"({"tariffs":{"vat_factor":1e400}})", &config).empty());
}

TEST(HouseFile, OptionalSectionsTakeDefaults) {
  json j = DefaultJson();
  j.erase("comfort_mpc");
  j.erase("kf");
  HouseFileResult r = ParseHouseJson(j.dump());
  ASSERT_TRUE(r.ok()) << Describe(r);
  EXPECT_EQ(r.house.comfort_mpc.horizon_steps, 4);
  EXPECT_DOUBLE_EQ(r.house.kf.sample_time_s, 3600.0);
}

TEST(HouseFile, DailyGainsAreOptionalAndRoundTrip) {
  // Absent: none, and not written back (old files stay as they were).
  EXPECT_TRUE(testing::DefaultHouse().rooms[0].daily_gains_w.empty());
  EXPECT_EQ(DefaultJson()["rooms"][0].count("daily_gains_w"), 0u);
  json j = DefaultJson();
  json gains = json::array();
  for (int h = 0; h < 24; ++h) gains.push_back(h == 17 ? 650.0 : -20.0);
  j["rooms"][1]["daily_gains_w"] = gains;
  HouseFileResult r = ParseHouseJson(j.dump());
  ASSERT_TRUE(r.ok()) << Describe(r);
  ASSERT_EQ(r.house.rooms[1].daily_gains_w.size(), 24u);
  EXPECT_DOUBLE_EQ(r.house.rooms[1].daily_gains_w[17], 650.0);
  EXPECT_TRUE(r.house.rooms[0].daily_gains_w.empty());
  EXPECT_DOUBLE_EQ(r.house.TotalDailyGainW(17 * 3600 + 86400 * 3), 650.0);
  EXPECT_EQ(json::parse(HouseToJson(r.house))["rooms"][1]["daily_gains_w"], gains);
  // Not 24 values, or one out of range: named by pointer.
  j["rooms"][1]["daily_gains_w"] = json::array({1.0, 2.0});
  j["rooms"][2]["daily_gains_w"] = gains;
  j["rooms"][2]["daily_gains_w"][5] = 1e6;
  r = ParseHouseJson(j.dump());
  EXPECT_TRUE(HasProblem(r, "/rooms/1/daily_gains_w")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/rooms/2/daily_gains_w/5")) << Describe(r);
}

TEST(HouseFile, TheComfortBandHasColdAndWarmSidesAndBandKIsTheSymmetricShorthand) {
  // The default house: 0.5 K cold, 1.5 K warm; written back as both sides.
  EXPECT_DOUBLE_EQ(testing::DefaultHouse().comfort.band_cold_k, 0.5);
  EXPECT_DOUBLE_EQ(testing::DefaultHouse().comfort.band_warm_k, 1.5);
  EXPECT_DOUBLE_EQ(DefaultJson()["comfort"]["band_warm_k"].get<double>(), 1.5);
  // Neither given: the defaults 0.5 / 1.5.
  json j = DefaultJson();
  j["comfort"].erase("band_cold_k");
  j["comfort"].erase("band_warm_k");
  HouseFileResult r = ParseHouseJson(j.dump());
  ASSERT_TRUE(r.ok()) << Describe(r);
  EXPECT_DOUBLE_EQ(r.house.comfort.band_cold_k, 0.5);
  EXPECT_DOUBLE_EQ(r.house.comfort.band_warm_k, 1.5);
  // band_k alone: both sides equal it (a file written before issue 30 keeps its band).
  j["comfort"]["band_k"] = 1.0;
  r = ParseHouseJson(j.dump());
  ASSERT_TRUE(r.ok()) << Describe(r);
  EXPECT_DOUBLE_EQ(r.house.comfort.band_cold_k, 1.0);
  EXPECT_DOUBLE_EQ(r.house.comfort.band_warm_k, 1.0);
  // band_k with one side: that side overrides.
  j["comfort"]["band_warm_k"] = 2.0;
  r = ParseHouseJson(j.dump());
  ASSERT_TRUE(r.ok()) << Describe(r);
  EXPECT_DOUBLE_EQ(r.house.comfort.band_cold_k, 1.0);
  EXPECT_DOUBLE_EQ(r.house.comfort.band_warm_k, 2.0);
  // Out of range: named by pointer.
  j["comfort"]["band_k"] = -1.0;
  r = ParseHouseJson(j.dump());
  EXPECT_TRUE(HasProblem(r, "/comfort/band_k")) << Describe(r);
  j["comfort"]["band_k"] = 1.0;
  j["comfort"]["band_warm_k"] = 11.0;
  r = ParseHouseJson(j.dump());
  EXPECT_TRUE(HasProblem(r, "/comfort/band_warm_k")) << Describe(r);
}

TEST(HouseFile, RejectsOutOfRangeSettings) {
  json j = DefaultJson();
  j["comfort"]["default_reference_c"] = 35.0;
  j["ekf"]["measurement_variance_k2"] = 0.0;
  j["rooms"][0]["floor_bias"] = 1.5;
  j["heat_pump"]["c2_per_w"] = 1e-4;
  HouseFileResult r = ParseHouseJson(j.dump());
  EXPECT_TRUE(HasProblem(r, "/comfort/default_reference_c")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/ekf/measurement_variance_k2")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/rooms/0/floor_bias")) << Describe(r);
  EXPECT_TRUE(HasProblem(r, "/heat_pump/c2_per_w")) << Describe(r);
}

}  // namespace
}  // namespace heatmpc
