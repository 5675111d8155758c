// heatmpc backup / heatmpc restore: a verified online copy of a data folder's database while
// the server runs, and its restore into a data folder no server is using (docs/service.md,
// "Backups").
#include "db/backup.h"

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>

#include "server/cli.h"
#include "server/data_dir_lock.h"

namespace heatmpc::cli {
namespace {

constexpr const char* kDatabaseFile = "heatmpc.sqlite";

struct BackupOptions {
  std::string data_dir = "data";
  std::string path;  // --to for backup, --from for restore
  bool replace = false;
};

int RunBackup(const BackupOptions& o) {
  const std::string source = o.data_dir + "/" + kDatabaseFile;
  if (Status s = db::BackupDatabase(source, o.path); !s.ok()) {
    std::fprintf(stderr, "heatmpc backup: %s\n", s.message().c_str());
    return 1;
  }
  std::printf("backed up %s to %s (%ju bytes, integrity checked)\n", source.c_str(), o.path.c_str(),
              static_cast<uintmax_t>(std::filesystem::file_size(o.path)));
  return 0;
}

int RunRestore(const BackupOptions& o) {
  if (Status s = db::VerifyBackup(o.path); !s.ok()) {
    std::fprintf(stderr, "heatmpc restore: %s\n", s.message().c_str());
    return 1;
  }
  std::filesystem::create_directories(o.data_dir);
  // The server's own lock: no server may run on the folder while its database is replaced.
  StatusOr<DataDirLock> lock = DataDirLock::Acquire(o.data_dir);
  if (!lock.ok()) {
    std::fprintf(stderr, "heatmpc restore: %s\n", lock.status().message().c_str());
    return 1;
  }
  const std::filesystem::path target = std::filesystem::path(o.data_dir) / kDatabaseFile;
  if (std::filesystem::exists(target)) {
    if (!o.replace) {
      std::fprintf(stderr,
                   "heatmpc restore: %s exists; --replace keeps it beside as "
                   "%s.before-restore-<time> and restores over it\n",
                   target.c_str(), kDatabaseFile);
      return 1;
    }
    // Kept, with its WAL and shared-memory files, never deleted.
    const std::string suffix = ".before-restore-" + std::to_string(std::time(nullptr));
    for (const char* part : {"", "-wal", "-shm"}) {
      const std::filesystem::path from = target.string() + part;
      if (std::filesystem::exists(from)) {
        std::filesystem::rename(from, target.string() + suffix + part);
      }
    }
  }
  // The same verified copy as a backup, from the backup file into the folder.
  if (Status s = db::BackupDatabase(o.path, target.string()); !s.ok()) {
    std::fprintf(stderr, "heatmpc restore: %s\n", s.message().c_str());
    return 1;
  }
  std::printf("restored %s into %s\n", o.path.c_str(), target.c_str());
  return 0;
}

}  // namespace

void AddBackupCommands(CLI::App* parent, CommandRun* run) {
  auto b = std::make_shared<BackupOptions>();
  CLI::App* backup = parent->add_subcommand(
      "backup", "a verified copy of DATA_DIR's database, also while the server runs");
  backup->add_option("--data-dir", b->data_dir, "the server's data folder")->capture_default_str();
  backup->add_option("--to", b->path, "the backup file to write (never overwritten)")->required();
  backup->callback([b, run] { *run = [b] { return RunBackup(*b); }; });

  auto r = std::make_shared<BackupOptions>();
  CLI::App* restore =
      parent->add_subcommand("restore", "put a backup back into a data folder no server is using");
  restore->add_option("--data-dir", r->data_dir, "the data folder to restore into")
      ->capture_default_str();
  restore->add_option("--from", r->path, "the backup file")
      ->required()
      ->check(ReadableFile("backup file"));
  restore->add_flag("--replace", r->replace,
                    "restore over an existing database, keeping it as heatmpc.sqlite."
                    "before-restore-<time>");
  restore->callback([r, run] { *run = [r] { return RunRestore(*r); }; });
}

}  // namespace heatmpc::cli
