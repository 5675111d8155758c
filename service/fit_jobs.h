#pragma once
// The fit queue (docs/identification.md, "Fit jobs"): one thread, process-wide, runs one
// identification at a time, at a lower scheduling priority than the control steps, so a
// fit never delays a setpoint read (reads take no lock) or a control step (the step
// workers win the CPU). Identification is Levenberg-Marquardt, not Ipopt, so it takes no
// solver lock (docs/solvers.md). Cancelling a running fit raises the flag its Work gets; the
// service hands it to Identify as IdentificationOptions::should_stop, which the
// Levenberg-Marquardt loop checks every few simulations, so the fit ends within
// milliseconds and stores nothing (docs/identification.md, "Time budget and
// cancellation"). The destructor raises it too, so a shutdown does not wait for a fit.
//
// Thread-safety: every method may be called from any thread.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <thread>

#include "db/store.h"
#include "service/thread_annotations.h"

namespace heatmpc::service {

class FitJobs {
 public:
  // Runs one job; cancelled turns true when the job is cancelled while it runs.
  using Work = std::function<void(db::FitJobRecord job, const std::atomic<bool>& cancelled)>;
  explicit FitJobs(Work work);
  // Stops the running fit (its flag) and waits for it to return; drops the queue (the
  // store marks those jobs at the next start).
  ~FitJobs();
  FitJobs(const FitJobs&) = delete;
  FitJobs& operator=(const FitJobs&) = delete;

  void Enqueue(const db::FitJobRecord& job);
  enum class Cancelled { kFromQueue, kWhileRunning, kNotActive };
  Cancelled Cancel(int64_t id);
  // Whether a job of the house is queued or running.
  bool Active(const std::string& house_id) const;
  // Blocks until the queue is empty and nothing runs (tests, shutdown).
  void WaitIdle();
  // Blocks until job id is not running (it returned, or never ran) or timeout passed;
  // true when it is not running.
  bool WaitNotRunning(int64_t id, std::chrono::milliseconds timeout);

 private:
  void Loop();
  const Work work_;
  mutable Mutex mutex_;
  std::condition_variable changed_;
  std::deque<db::FitJobRecord> queue_ GUARDED_BY(mutex_);
  int64_t running_id_ GUARDED_BY(mutex_) = 0;
  std::string running_house_ GUARDED_BY(mutex_);
  std::atomic<bool> cancel_running_{false};
  bool stopping_ GUARDED_BY(mutex_) = false;
  std::thread thread_;
};

}  // namespace heatmpc::service
