#pragma once
// SQLite storage for heatmpc: one database file per server data folder, opened in WAL
// mode, with versioned migrations (PRAGMA user_version). Nothing outside db/ sees SQL.
//
// Thread-safety: a Database is one SQLite connection; use it from one thread at a time
// (callers hold a lock), or open one per thread.

#include <memory>
#include <string>
#include <vector>

#include "core/common/status.h"

struct sqlite3;

namespace heatmpc::db {

class Database {
 public:
  // Opens (creating if needed) the database at path and applies pending migrations.
  // ":memory:" opens a private in-memory database.
  static StatusOr<std::unique_ptr<Database>> Open(const std::string& path);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // The schema version after migrations (number of migrations applied).
  int schema_version() const;
  // Number of migrations this build knows.
  static int LatestSchemaVersion();
  // The journal mode in force ("wal" for a file database).
  std::string journal_mode() const;

  sqlite3* handle() const { return db_; }
  Status Execute(const std::string& sql);

 private:
  explicit Database(sqlite3* db) : db_(db) {}
  Status Migrate();
  sqlite3* db_;
};

}  // namespace heatmpc::db
