#pragma once
// One server per data folder: an exclusive lock on DATA_DIR/heatmpc.lock (flock), held for
// the life of the process and released by the kernel when it ends, however it ends (also
// kill -9), so a stale lock file never blocks a restart. The file records the holder's pid
// for the error message a second server prints.

#include <string>

#include "core/common/status.h"

namespace heatmpc::cli {

class DataDirLock {
 public:
  // FailedPrecondition naming the folder and the holder's pid when another process holds it.
  static StatusOr<DataDirLock> Acquire(const std::string& data_dir);
  DataDirLock(DataDirLock&& other) noexcept;
  DataDirLock& operator=(DataDirLock&&) = delete;
  ~DataDirLock();

 private:
  explicit DataDirLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace heatmpc::cli
