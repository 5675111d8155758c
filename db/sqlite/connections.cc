#include "db/sqlite/connections.h"

#include <algorithm>

namespace heatmpc::db::sqlite {

StatusOr<std::unique_ptr<Connections>> Connections::Open(const std::string& path,
                                                         int read_connections) {
  std::unique_ptr<Connections> c(new Connections());
  auto writer = Database::Open(path);
  if (!writer.ok()) return writer.status();
  c->writer_ = std::move(writer).value();
  const int readers = path == ":memory:" ? 0 : std::max(1, read_connections);
  for (int i = 0; i < readers; ++i) {
    auto reader = Database::Open(path);
    if (!reader.ok()) return reader.status();
    c->free_readers_.push_back((*reader)->handle());
    c->readers_.push_back(std::move(reader).value());
  }
  return c;
}

sqlite3* Connections::AcquireReader() {
  if (readers_.empty()) {
    write_mutex_.lock();
    return writer_->handle();
  }
  std::unique_lock<std::mutex> lock(read_mutex_);
  reader_free_.wait(lock, [this] { return !free_readers_.empty(); });
  sqlite3* db = free_readers_.back();
  free_readers_.pop_back();
  return db;
}

void Connections::ReleaseReader(sqlite3* db) {
  if (readers_.empty()) {
    write_mutex_.unlock();
    return;
  }
  {
    std::lock_guard<std::mutex> lock(read_mutex_);
    free_readers_.push_back(db);
  }
  reader_free_.notify_one();
}

Status Connections::SetMaxPageCount(int64_t pages) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  // SQLite never sets the limit below the file's current size; 0 means "no limit".
  const int64_t limit = pages > 0 ? pages : 4294967294LL;
  return writer_->Execute("PRAGMA max_page_count=" + std::to_string(limit));
}

}  // namespace heatmpc::db::sqlite
