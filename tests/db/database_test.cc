#include "db/database.h"

#include <gtest/gtest.h>

#include <filesystem>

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

TEST(Database, UnopenablePathIsAnError) {
  auto db = Database::Open("/nonexistent-dir/x/heatmpc.sqlite");
  EXPECT_FALSE(db.ok());
}

}  // namespace
}  // namespace heatmpc::db
