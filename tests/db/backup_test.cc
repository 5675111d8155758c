// Issue 25: a backup leaves only its file, and a target folder that is missing or not a
// folder is refused, named, before anything is copied.
#include "db/backup.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "db/store.h"

namespace heatmpc::db {
namespace {

class DbBackup : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("heatmpc_backup_test_" + std::to_string(getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_ / "data");
    std::filesystem::create_directories(dir_ / "backups");
    auto store = Store::Open(Source());
    ASSERT_TRUE(store.ok()) << store.status().message();
    store_ = std::move(store).value();
    // A write the WAL holds while the store stays open, as in a running server.
    ASSERT_TRUE(
        store_->samples().AddMeasurements("h", {{100, "{a}", {{"a", 1.0}}}}, {"a"}, 1).ok());
  }
  void TearDown() override {
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  std::string Source() const { return (dir_ / "data" / "heatmpc.sqlite").string(); }
  std::set<std::string> Files(const std::filesystem::path& folder) const {
    std::set<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(folder)) {
      names.insert(entry.path().filename().string());
    }
    return names;
  }
  static std::string Quoted(const std::filesystem::path& path) {
    std::string quoted = "'";
    quoted += path.string();
    quoted += '\'';
    return quoted;
  }
  std::filesystem::path dir_;
  std::unique_ptr<Store> store_;
};

TEST_F(DbBackup, ABackupOfARunningDatabaseLeavesOnlyItsFile) {
  const std::string target = (dir_ / "backups" / "b.sqlite").string();
  ASSERT_TRUE(BackupDatabase(Source(), target).ok());
  EXPECT_EQ(Files(dir_ / "backups"), std::set<std::string>{"b.sqlite"});
  // Checking or restoring from it later leaves nothing beside it either.
  ASSERT_TRUE(VerifyBackup(target).ok());
  EXPECT_EQ(Files(dir_ / "backups"), std::set<std::string>{"b.sqlite"});
  const std::string restored = (dir_ / "backups" / "restored.sqlite").string();
  ASSERT_TRUE(BackupDatabase(target, restored).ok());
  EXPECT_EQ(Files(dir_ / "backups"), (std::set<std::string>{"b.sqlite", "restored.sqlite"}));
  auto reopened = Store::Open(restored);
  ASSERT_TRUE(reopened.ok()) << reopened.status().message();
  auto latest = (*reopened)->samples().LatestMeasurement("h");
  ASSERT_TRUE(latest.ok() && latest->has_value());
  EXPECT_EQ((*latest)->time_s, 100);
}

TEST_F(DbBackup, AMissingOrNonFolderTargetIsRefusedNamingItBeforeCopying) {
  const std::filesystem::path missing = dir_ / "no-such-folder";
  const Status s = BackupDatabase(Source(), (missing / "b.sqlite").string());
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find(Quoted(missing)), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("does not exist"), std::string::npos) << s.message();
  EXPECT_FALSE(std::filesystem::exists(missing));

  const std::filesystem::path file = dir_ / "backups" / "a-file";
  std::ofstream(file) << "x";
  const Status t = BackupDatabase(Source(), (file / "b.sqlite").string());
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.message().find(Quoted(file)), std::string::npos) << t.message();
  EXPECT_NE(t.message().find("not a folder"), std::string::npos) << t.message();
  EXPECT_EQ(Files(dir_ / "backups"), std::set<std::string>{"a-file"});
}

}  // namespace
}  // namespace heatmpc::db
