#include "db/store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>

namespace heatmpc::db {
namespace {

class DbStore : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() / ("heatmpc_store_test_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
    auto store = Store::Open((dir_ / "s.sqlite").string());
    ASSERT_TRUE(store.ok()) << store.status().message();
    store_ = std::move(store).value();
  }
  void TearDown() override {
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir_;
  std::unique_ptr<Store> store_;
};

TEST_F(DbStore, SampleAtTheSameTimeReplacesAllItsSeries) {
  ASSERT_TRUE(
      store_->samples().AddMeasurements("h", {{100, "{a}", {{"a", 1.0}, {"b", 2.0}}}}, {"a", "b"}, 1).ok());
  ASSERT_TRUE(store_->samples().AddMeasurements("h", {{100, "{a2}", {{"a", 3.0}}}}, {"a", "b"}, 2).ok());
  auto a = store_->samples().Series("h", "a", 0, 1000);
  auto b = store_->samples().Series("h", "b", 0, 1000);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size(), 1u);
  EXPECT_EQ((*a)[0].value, 3.0);
  EXPECT_TRUE(b->empty());
  auto latest = store_->samples().LatestMeasurement("h");
  ASSERT_TRUE(latest.ok() && latest->has_value());
  EXPECT_EQ((*latest)->body, "{a2}");
  EXPECT_TRUE(store_->samples().Series("other", "a", 0, 1000)->empty());
}

TEST_F(DbStore, SeriesRangeIsHalfOpenAndOrdered) {
  std::vector<MeasurementRecord> samples;
  for (int i = 9; i >= 0; --i) samples.push_back({i * 900, "{}", {{"x", double(i)}}});
  ASSERT_TRUE(store_->samples().AddMeasurements("h", samples, {"x"}, 1).ok());
  auto points = store_->samples().Series("h", "x", 900, 4 * 900);
  ASSERT_TRUE(points.ok());
  ASSERT_EQ(points->size(), 3u);
  EXPECT_EQ((*points)[0].time_s, 900);
  EXPECT_EQ((*points)[2].time_s, 2700);
}

TEST_F(DbStore, ForecastReplacesFromTheFirstNewPoint) {
  ASSERT_TRUE(
      store_->forecasts().ReplaceForecast("h", "prices", 5, 6, {{0, 1, 0}, {3600, 2, 0}, {7200, 3, 0}}).ok());
  ASSERT_TRUE(store_->forecasts().ReplaceForecast("h", "prices", 7, 8, {{3600, 9, 0}}).ok());
  auto points = store_->forecasts().Forecast("h", "prices", 0, INT64_MAX);
  ASSERT_TRUE(points.ok());
  ASSERT_EQ(points->size(), 2u);
  EXPECT_EQ((*points)[1].value_a, 9.0);
  EXPECT_EQ(*store_->forecasts().ForecastIssuedAt("h", "prices"), 7);
  EXPECT_FALSE(store_->forecasts().ReplaceForecast("h", "prices", 7, 8, {}).ok());
}

TEST_F(DbStore, StepIsOneTransactionAndTheNewestStateWins) {
  StepRecord step;
  step.time_s = 900;
  step.setpoints.valves_open = {true, false};
  step.loop_state = "state-900";
  step.values = {{"setpoint_heat_pump_on", 1.0}};
  step.events = {{900, "fallback", "why"}};
  ASSERT_TRUE(store_->steps().SaveStep("h", step).ok());
  step.time_s = 1800;
  step.loop_state = "state-1800";
  step.events = {{1800, "fallback", "why"}};
  ASSERT_TRUE(store_->steps().SaveStep("h", step).ok());
  auto state = store_->steps().LatestLoopState("h");
  ASSERT_TRUE(state.ok() && state->has_value());
  EXPECT_EQ((*state)->state, "state-1800");
  EXPECT_EQ(*store_->steps().CountEvents("h", "fallback", 0, 1800), 1);
  EXPECT_EQ(*store_->steps().CountEvents("h", "fallback", 0, 2000), 2);
}

// A failure in the middle of a step's transaction (the events insert, after setpoints,
// loop state and series were written) leaves nothing of that step behind.
TEST_F(DbStore, AStepThatFailsHalfwayLeavesNothingBehind) {
  StepRecord step;
  step.time_s = 900;
  step.setpoints.valves_open = {true};
  step.loop_state = "state-900";
  step.plan = "{plan}";
  step.values = {{"setpoint_heat_pump_on", 1.0}};
  ASSERT_TRUE(store_->steps().SaveStep("h", step).ok());
  // A second connection installs a trigger that makes every event insert fail.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir_ / "s.sqlite").string().c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "CREATE TRIGGER fail_events BEFORE INSERT ON events BEGIN "
                         "SELECT RAISE(ABORT, 'injected failure'); END;",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  step.time_s = 1800;
  step.loop_state = "state-1800";
  step.values = {{"setpoint_heat_pump_on", 0.0}, {"another_series", 5.0}};
  step.events = {{1800, "fallback", "why"}};
  const Status failed = store_->steps().SaveStep("h", step);
  EXPECT_FALSE(failed.ok());
  EXPECT_NE(failed.message().find("injected failure"), std::string::npos) << failed.message();
  auto state = store_->steps().LatestLoopState("h");
  ASSERT_TRUE(state.ok() && state->has_value());
  EXPECT_EQ((*state)->state, "state-900");
  EXPECT_EQ(store_->samples().Series("h", "setpoint_heat_pump_on", 0, 10000)->size(), 1u);
  EXPECT_TRUE(store_->samples().Series("h", "another_series", 0, 10000)->empty());
  EXPECT_EQ(*store_->steps().CountEvents("h", "fallback", 0, 10000), 0);
  // Once the cause is gone the same step commits.
  ASSERT_EQ(sqlite3_exec(db, "DROP TRIGGER fail_events", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  ASSERT_TRUE(store_->steps().SaveStep("h", step).ok());
  EXPECT_EQ((*store_->steps().LatestLoopState("h"))->state, "state-1800");
}

TEST_F(DbStore, HousesAreUniqueAndReferencesKeepTheNewestPerRoom) {
  ASSERT_TRUE(store_->houses().CreateHouse({"a", "{}", 1}).ok());
  EXPECT_EQ(store_->houses().CreateHouse({"a", "{}", 2}).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(store_->forecasts().SaveReferences("a", {{"0.1", 20}, {"0.2", 22}}, 10, 11).ok());
  ASSERT_TRUE(store_->forecasts().SaveReferences("a", {{"0.1", 23}}, 20, 21).ok());
  auto refs = store_->forecasts().References("a");
  ASSERT_TRUE(refs.ok());
  EXPECT_EQ(refs->at("0.1"), 23.0);
  EXPECT_EQ(refs->at("0.2"), 22.0);
}

// A fit that finishes after its house was deleted stores nothing: no version of no house.
TEST_F(DbStore, AModelVersionOfADeletedHouseIsRefusedAndStoresNothing) {
  ASSERT_TRUE(store_->houses().CreateHouse({"a", "{}", 1}).ok());
  ModelVersionRecord v;
  v.origin = "fit";
  v.house_json = "{}";
  ASSERT_TRUE(store_->houses().AddModelVersion("a", &v, false, {1, "model_version_added", ""}).ok());
  EXPECT_EQ(v.version, 1);
  ASSERT_TRUE(store_->houses().DeleteHouse("a").ok());
  ModelVersionRecord late;
  late.origin = "fit";
  late.house_json = "{}";
  EXPECT_EQ(store_->houses().AddModelVersion("a", &late, false, {2, "model_version_added", ""}).code(),
            StatusCode::kNotFound);
  auto versions = store_->houses().ModelVersions("a", false);
  ASSERT_TRUE(versions.ok());
  EXPECT_TRUE(versions->empty());
}

TEST_F(DbStore, StoredDataSurvivesReopening) {
  ASSERT_TRUE(store_->samples().AddMeasurements("h", {{100, "{}", {{"a", 1.0}}}}, {"a"}, 1).ok());
  store_.reset();
  auto reopened = Store::Open((dir_ / "s.sqlite").string());
  ASSERT_TRUE(reopened.ok());
  EXPECT_EQ((*reopened)->samples().Series("h", "a", 0, 1000)->size(), 1u);
}

}  // namespace
}  // namespace heatmpc::db
