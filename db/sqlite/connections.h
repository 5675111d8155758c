#pragma once
// The SQLite backend's connections, shared by its per-aggregate stores: one writer behind a
// mutex (SQLite has one writer at a time anyway) and a pool of readers, so that in WAL mode
// reads never wait for a writer. An in-memory database is private to its connection, so
// there reads share the writer.
//
// Thread-safety: safe from any thread; Writer and Reader are scoped leases.

#include <sqlite3.h>

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "db/database.h"

namespace heatmpc::db::sqlite {

class Connections {
 public:
  // Opens the writer (applying migrations) and read_connections readers.
  static StatusOr<std::unique_ptr<Connections>> Open(const std::string& path, int read_connections);

  // Holds the write lock while alive.
  class Writer {
   public:
    explicit Writer(Connections& c) : lock_(c.write_mutex_), db_(c.writer_->handle()) {}
    sqlite3* get() const { return db_; }

   private:
    std::lock_guard<std::mutex> lock_;
    sqlite3* db_;
  };

  // A read connection while alive.
  class Reader {
   public:
    explicit Reader(Connections& c) : c_(c), db_(c.AcquireReader()) {}
    ~Reader() { c_.ReleaseReader(db_); }
    Reader(const Reader&) = delete;
    Reader& operator=(const Reader&) = delete;
    sqlite3* get() const { return db_; }

   private:
    Connections& c_;
    sqlite3* db_;
  };

  // PRAGMA max_page_count (StoreOptions); 0 restores SQLite's default maximum.
  Status SetMaxPageCount(int64_t pages);

 private:
  Connections() = default;
  sqlite3* AcquireReader();
  void ReleaseReader(sqlite3* db);

  std::mutex write_mutex_;
  std::unique_ptr<Database> writer_;  // GUARDED_BY(write_mutex_)
  std::mutex read_mutex_;
  std::condition_variable reader_free_;
  std::vector<std::unique_ptr<Database>> readers_;
  std::vector<sqlite3*> free_readers_;  // GUARDED_BY(read_mutex_)
};

}  // namespace heatmpc::db::sqlite
