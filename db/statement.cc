#include "db/statement.h"

#include <sqlite3.h>

namespace heatmpc::db {

Status SqliteError(sqlite3* db, int rc, const std::string& what) {
  // SQLITE_FULL: the disk (or the page limit) is full. The transaction is rolled back, so
  // nothing is half-written; the caller answers 507 and the next write may succeed once
  // space returns (docs/service.md, "Disk full").
  if (rc == SQLITE_FULL || sqlite3_extended_errcode(db) == SQLITE_FULL) {
    return Unavailable(
               "the database is full (no space left on its disk or its page limit "
               "reached): nothing was stored; free space and send it again")
        .WithReason("storage_full");
  }
  return Internal("sqlite " + what + ": " + sqlite3_errmsg(db));
}

Statement::Statement(sqlite3* db, const char* sql) : db_(db) {
  if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
    status_ = Internal(std::string("sqlite prepare: ") + sqlite3_errmsg(db));
  }
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement& Statement::Bind(int index, int64_t value) {
  if (status_.ok()) sqlite3_bind_int64(stmt_, index, value);
  return *this;
}
Statement& Statement::Bind(int index, double value) {
  if (status_.ok()) sqlite3_bind_double(stmt_, index, value);
  return *this;
}
Statement& Statement::Bind(int index, const std::string& value) {
  if (status_.ok()) {
    sqlite3_bind_text(stmt_, index, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT);
  }
  return *this;
}
Statement& Statement::BindBlob(int index, const std::string& bytes) {
  if (status_.ok()) {
    sqlite3_bind_blob(stmt_, index, bytes.data(), static_cast<int>(bytes.size()), SQLITE_TRANSIENT);
  }
  return *this;
}
Statement& Statement::BindNull(int index) {
  if (status_.ok()) sqlite3_bind_null(stmt_, index);
  return *this;
}

bool Statement::Step() {
  if (!status_.ok()) return false;
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc != SQLITE_DONE) status_ = SqliteError(db_, rc, "step");
  return false;
}

Status Statement::Run() {
  while (Step()) {
  }
  Status result = status_;
  Reset();
  return result;
}

void Statement::Reset() {
  if (stmt_ == nullptr) return;
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

int64_t Statement::Int(int column) const { return sqlite3_column_int64(stmt_, column); }
double Statement::Double(int column) const { return sqlite3_column_double(stmt_, column); }
bool Statement::IsNull(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}
std::string Statement::Text(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_, column);
  if (text == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(text),
                     static_cast<size_t>(sqlite3_column_bytes(stmt_, column)));
}

std::string Statement::Blob(int column) const {
  const void* bytes = sqlite3_column_blob(stmt_, column);
  if (bytes == nullptr) return {};
  return std::string(static_cast<const char*>(bytes),
                     static_cast<size_t>(sqlite3_column_bytes(stmt_, column)));
}

Transaction::Transaction(sqlite3* db) : db_(db) {
  char* error = nullptr;
  if (const int rc = sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, &error);
      rc != SQLITE_OK) {
    status_ = SqliteError(db, rc, std::string("begin: ") + (error ? error : "unknown"));
    sqlite3_free(error);
  } else {
    open_ = true;
  }
}

Transaction::~Transaction() {
  if (open_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

Status Transaction::Commit() {
  if (!open_) return status_.ok() ? Internal("transaction not open") : status_;
  char* error = nullptr;
  if (const int rc = sqlite3_exec(db_, "COMMIT", nullptr, nullptr, &error); rc != SQLITE_OK) {
    Status s = SqliteError(db_, rc, std::string("commit: ") + (error ? error : "unknown"));
    sqlite3_free(error);
    return s;
  }
  open_ = false;
  return Status::Ok();
}

}  // namespace heatmpc::db
