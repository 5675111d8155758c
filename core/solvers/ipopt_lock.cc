#include "core/solvers/ipopt_lock.h"

namespace heatmpc {

std::mutex& IpoptProcessMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace heatmpc
