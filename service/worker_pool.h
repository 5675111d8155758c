#pragma once
// A fixed pool of threads that runs control steps, so the number of CPU-heavy solves at
// once is bounded by the pool, not by the number of HTTP connections. (Ipopt solves are
// additionally serialised inside core; see docs/solvers.md.)
//
// Thread-safety: Run may be called from any thread; it blocks until the task has run.

#include <condition_variable>
#include <deque>
#include <functional>
#include <thread>
#include <vector>

#include "service/thread_annotations.h"

namespace heatmpc::service {

class WorkerPool {
 public:
  explicit WorkerPool(int threads);
  ~WorkerPool();  // finishes queued tasks, then joins
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Runs task on a worker and waits for it. What the task throws is rethrown here, in the
  // caller's thread; the worker carries on with the next task.
  void Run(const std::function<void()>& task);
  int queued() const;
  // True when a task submitted now would be one of more than max_waiting tasks waiting
  // for a worker (all workers busy and max_waiting already queued): the overload bound.
  bool WouldWaitBeyond(int max_waiting) const;

 private:
  void Loop();
  mutable Mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> tasks_ GUARDED_BY(mutex_);
  bool stopping_ GUARDED_BY(mutex_) = false;
  int running_ GUARDED_BY(mutex_) = 0;  // tasks on a worker now
  std::vector<std::thread> threads_;
};

}  // namespace heatmpc::service
