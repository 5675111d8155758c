#pragma once
// Online backup and restore of a heatmpc database (SQLite's backup API): a consistent copy
// while the server runs (WAL readers do not block its writes), verified before it is kept.

#include <string>

#include "core/common/status.h"

namespace heatmpc::db {

// Copies the database at source_path to target_path. The copy is written beside the target
// as target_path + ".partial", checked (PRAGMA integrity_check, a heatmpc schema this build
// knows) and renamed into place, so target_path is either a complete, verified backup or
// absent. Never overwrites: FailedPrecondition when target_path exists, and when its folder
// is missing, not a folder or not writable (named, before anything is copied). The copy is
// in rollback-journal mode, so it is one file: no -wal or -shm beside it, then or later.
Status BackupDatabase(const std::string& source_path, const std::string& target_path);

// Checks that path is an intact heatmpc database this build can open: integrity_check ok,
// schema version 1..Database::LatestSchemaVersion(), a houses table. Opens it read-only.
Status VerifyBackup(const std::string& path);

}  // namespace heatmpc::db
