#include "db/database.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>

namespace heatmpc::db {
namespace {

TEST(Database, FileDatabaseUsesWalAndAppliesMigrationsOnce) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("heatmpc_db_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "heatmpc.sqlite").string();
  {
    auto db = Database::Open(path);
    ASSERT_TRUE(db.ok()) << db.status().message();
    EXPECT_EQ((*db)->journal_mode(), "wal");
    EXPECT_EQ((*db)->schema_version(), Database::LatestSchemaVersion());
    ASSERT_TRUE((*db)->Execute("INSERT INTO houses VALUES ('a', '{}', 1)").ok());
  }
  {
    // Reopening migrates nothing and keeps the data.
    auto db = Database::Open(path);
    ASSERT_TRUE(db.ok()) << db.status().message();
    EXPECT_EQ((*db)->schema_version(), Database::LatestSchemaVersion());
    EXPECT_FALSE((*db)->Execute("INSERT INTO houses VALUES ('a', '{}', 2)").ok());
  }
  std::filesystem::remove_all(dir);
}

// Restoring a house reads its newest forecast issue of each kind; with thousands of houses
// a table scan there made start-up quadratic in the houses (docs/scaling.md).
TEST(Database, TheNewestForecastIssueOfAHouseIsAnIndexLookup) {
  auto db = Database::Open(":memory:");
  ASSERT_TRUE(db.ok()) << db.status().message();
  sqlite3_stmt* stmt = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2((*db)->handle(),
                               "EXPLAIN QUERY PLAN SELECT issued_at_s FROM forecast_issues "
                               "WHERE house_id = ? AND kind = ? ORDER BY id DESC LIMIT 1",
                               -1, &stmt, nullptr),
            SQLITE_OK);
  std::string plan;
  while (sqlite3_step(stmt) == SQLITE_ROW) {
    plan += reinterpret_cast<const char*>(sqlite3_column_text(stmt, 3));
    plan += "; ";
  }
  sqlite3_finalize(stmt);
  EXPECT_NE(plan.find("USING INDEX forecast_issues_by_house_kind"), std::string::npos) << plan;
  EXPECT_EQ(plan.find("TEMP B-TREE"), std::string::npos) << plan;
}

// A data folder holding someone else's file: refused with a clear message, and the file is
// left byte for byte as it was (a foreign SQLite database would otherwise get our tables).
TEST(Database, AForeignOrCorruptOrNewerFileIsRefusedAndLeftUntouched) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("heatmpc_db_foreign_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  auto read_all = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string text = (dir / "text.sqlite").string();
  std::ofstream(text) << "not a database at all";
  const std::string foreign = (dir / "foreign.sqlite").string();
  {
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open(foreign.c_str(), &h), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(h, "CREATE TABLE photos (id INTEGER)", nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(h);
  }
  const std::string newer = (dir / "newer.sqlite").string();
  {
    auto db = Database::Open(newer);
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE((*db)->Execute("PRAGMA user_version=999").ok());
  }
  for (const auto& [path, words] : {std::pair<std::string, std::string>{text, "not an SQLite"},
                                    {foreign, "another program"},
                                    {newer, "newer than this build"}}) {
    const std::string before = read_all(path);
    auto db = Database::Open(path);
    ASSERT_FALSE(db.ok()) << path;
    EXPECT_NE(db.status().message().find(words), std::string::npos) << db.status().message();
    EXPECT_EQ(read_all(path), before) << path << " was changed";
  }
  std::filesystem::remove_all(dir);
}

TEST(Database, UnopenablePathIsAnError) {
  auto db = Database::Open("/nonexistent-dir/x/heatmpc.sqlite");
  EXPECT_FALSE(db.ok());
}

}  // namespace
}  // namespace heatmpc::db
