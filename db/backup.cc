#include "db/backup.h"

#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "db/database.h"

namespace heatmpc::db {
namespace {

// An owned connection, closed however the function leaves.
struct Connection {
  sqlite3* handle = nullptr;
  ~Connection() { sqlite3_close(handle); }
};

std::string Message(sqlite3* handle) { return handle ? sqlite3_errmsg(handle) : "out of memory"; }

StatusOr<std::string> QueryOne(sqlite3* handle, const char* sql) {
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v2(handle, sql, -1, &stmt, nullptr) != SQLITE_OK) {
    return FailedPrecondition(Message(handle));
  }
  std::string value;
  const int rc = sqlite3_step(stmt);
  if (rc == SQLITE_ROW && sqlite3_column_text(stmt, 0) != nullptr) {
    value = reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0));
  }
  sqlite3_finalize(stmt);
  if (rc != SQLITE_ROW && rc != SQLITE_DONE) return FailedPrecondition(Message(handle));
  return value;
}

// The WAL and shared-memory files SQLite may leave beside path.
void RemoveWalFiles(const std::string& path) {
  std::error_code ignored;
  std::filesystem::remove(path + "-wal", ignored);
  std::filesystem::remove(path + "-shm", ignored);
}

}  // namespace

Status VerifyBackup(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) return NotFound("no file '" + path + "'");
  Connection c;
  if (sqlite3_open_v2(path.c_str(), &c.handle, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    return FailedPrecondition("cannot open '" + path + "': " + Message(c.handle));
  }
  StatusOr<std::string> integrity = QueryOne(c.handle, "PRAGMA integrity_check");
  if (!integrity.ok() || *integrity != "ok") {
    return FailedPrecondition("'" + path + "' is not an intact SQLite database: " +
                              (integrity.ok() ? *integrity : integrity.status().message()));
  }
  StatusOr<std::string> version = QueryOne(c.handle, "PRAGMA user_version");
  const int v = version.ok() && !version->empty() ? std::stoi(*version) : 0;
  StatusOr<std::string> houses =
      QueryOne(c.handle, "SELECT name FROM sqlite_master WHERE type='table' AND name='houses'");
  if (v < 1 || !houses.ok() || *houses != "houses") {
    return FailedPrecondition("'" + path + "' is not a heatmpc database");
  }
  if (v > Database::LatestSchemaVersion()) {
    return FailedPrecondition("'" + path + "' has schema version " + std::to_string(v) +
                              "; this build knows up to " +
                              std::to_string(Database::LatestSchemaVersion()));
  }
  return Status::Ok();
}

Status BackupDatabase(const std::string& source_path, const std::string& target_path) {
  if (std::filesystem::exists(target_path)) {
    return FailedPrecondition("'" + target_path + "' exists; a backup never overwrites a file");
  }
  // The folder is checked before anything is copied, so the answer names it rather than
  // SQLite's "unable to open database file" about the partial copy.
  std::filesystem::path folder = std::filesystem::path(target_path).parent_path();
  if (folder.empty()) folder = ".";
  std::error_code ec;
  const std::filesystem::file_status folder_status = std::filesystem::status(folder, ec);
  if (!std::filesystem::exists(folder_status)) {
    return FailedPrecondition("the folder '" + folder.string() + "' of the backup file '" +
                              target_path + "' does not exist: create it first");
  }
  if (!std::filesystem::is_directory(folder_status)) {
    return FailedPrecondition("'" + folder.string() + "' (in the backup file '" + target_path +
                              "') is not a folder");
  }
  if (access(folder.c_str(), W_OK | X_OK) != 0) {
    return FailedPrecondition("the folder '" + folder.string() + "' of the backup file '" +
                              target_path + "' is not writable by this user");
  }
  if (Status s = VerifyBackup(source_path); !s.ok()) return s;
  const std::string partial = target_path + ".partial";
  std::filesystem::remove(partial);
  {
    Connection source, target;
    // Read-write without create: a WAL database is read through its -shm file, which a
    // read-only connection may not be able to map; nothing is written to the source.
    if (sqlite3_open_v2(source_path.c_str(), &source.handle, SQLITE_OPEN_READWRITE, nullptr) !=
        SQLITE_OK) {
      return FailedPrecondition("cannot open '" + source_path + "': " + Message(source.handle));
    }
    sqlite3_busy_timeout(source.handle, 5000);
    if (sqlite3_open_v2(partial.c_str(), &target.handle, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE,
                        nullptr) != SQLITE_OK) {
      return FailedPrecondition("cannot create '" + partial + "': " + Message(target.handle));
    }
    sqlite3_backup* backup = sqlite3_backup_init(target.handle, "main", source.handle, "main");
    if (backup == nullptr) return Internal("backup: " + Message(target.handle));
    // Copy in steps of 256 pages; a step that meets the server's write lock waits and
    // retries (the backup restarts from a consistent snapshot when the source changes).
    int rc = SQLITE_OK;
    do {
      rc = sqlite3_backup_step(backup, 256);
      if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    } while (rc == SQLITE_OK || rc == SQLITE_BUSY || rc == SQLITE_LOCKED);
    sqlite3_backup_finish(backup);
    if (rc != SQLITE_DONE) {
      std::filesystem::remove(partial);
      RemoveWalFiles(partial);
      return Internal("backup failed: " + std::string(sqlite3_errstr(rc)));
    }
    // The copy carries the source's WAL mode in its header, so every later open of it
    // (the check below, a restore's read) would make -wal and -shm files beside it, which
    // a read-only connection leaves behind. A backup is one self-contained file: switch
    // the copy to a rollback journal, which leaves none (the server switches a restored
    // database back to WAL when it opens it).
    StatusOr<std::string> mode = QueryOne(target.handle, "PRAGMA journal_mode=DELETE");
    if (!mode.ok() || *mode != "delete") {
      sqlite3_close(target.handle);
      target.handle = nullptr;
      std::filesystem::remove(partial);
      RemoveWalFiles(partial);
      return Internal("backup: cannot set the copy's journal mode: " +
                      (mode.ok() ? *mode : mode.status().message()));
    }
  }
  RemoveWalFiles(partial);
  if (Status s = VerifyBackup(partial); !s.ok()) {
    std::filesystem::remove(partial);
    return s;
  }
  std::error_code error;
  std::filesystem::rename(partial, target_path, error);
  if (error) return Internal("cannot rename '" + partial + "': " + error.message());
  return Status::Ok();
}

}  // namespace heatmpc::db
