#pragma once
// A prepared SQLite statement with RAII finalisation and typed binding by position
// (1-based, as SQLite counts). Internal to db/.
//
// Thread-safety: used by the thread that holds its connection.

#include <cstdint>
#include <string>

#include "core/common/status.h"

struct sqlite3;
struct sqlite3_stmt;

namespace heatmpc::db {

// The status for SQLite result rc on db: Unavailable with reason "storage_full" when the
// disk or the page limit is full, else Internal naming what failed.
Status SqliteError(sqlite3* db, int rc, const std::string& what);

class Statement {
 public:
  Statement(sqlite3* db, const char* sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  const Status& status() const { return status_; }
  Statement& Bind(int index, int64_t value);
  Statement& Bind(int index, double value);
  Statement& Bind(int index, const std::string& value);
  Statement& BindNull(int index);
  Statement& BindBlob(int index, const std::string& bytes);
  // Steps once: true when a row is available, false when done; errors land in status().
  bool Step();
  // Runs to completion (for INSERT/UPDATE/DELETE) and resets for reuse.
  Status Run();
  void Reset();

  int64_t Int(int column) const;
  double Double(int column) const;
  bool IsNull(int column) const;
  std::string Text(int column) const;
  std::string Blob(int column) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  Status status_;
};

// BEGIN IMMEDIATE ... COMMIT; rolls back in the destructor unless committed.
class Transaction {
 public:
  explicit Transaction(sqlite3* db);
  ~Transaction();
  const Status& status() const { return status_; }
  Status Commit();

 private:
  sqlite3* db_;
  Status status_;
  bool open_ = false;
};

}  // namespace heatmpc::db
