#include "service/fit_jobs.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>

namespace heatmpc::service {

FitJobs::FitJobs(Work work) : work_(std::move(work)), thread_([this] { Loop(); }) {}

FitJobs::~FitJobs() {
  {
    MutexLock lock(mutex_);
    stopping_ = true;
    queue_.clear();
    cancel_running_ = true;  // the fit returns within milliseconds (should_stop)
  }
  changed_.notify_all();
  thread_.join();
}

void FitJobs::Enqueue(const db::FitJobRecord& job) {
  {
    MutexLock lock(mutex_);
    queue_.push_back(job);
  }
  changed_.notify_all();
}

FitJobs::Cancelled FitJobs::Cancel(int64_t id) {
  MutexLock lock(mutex_);
  auto it = std::find_if(queue_.begin(), queue_.end(),
                         [id](const db::FitJobRecord& j) { return j.id == id; });
  if (it != queue_.end()) {
    queue_.erase(it);
    return Cancelled::kFromQueue;
  }
  if (running_id_ == id) {
    cancel_running_ = true;
    return Cancelled::kWhileRunning;
  }
  return Cancelled::kNotActive;
}

bool FitJobs::Active(const std::string& house_id) const {
  MutexLock lock(mutex_);
  if (running_id_ != 0 && running_house_ == house_id) return true;
  return std::any_of(queue_.begin(), queue_.end(),
                     [&](const db::FitJobRecord& j) { return j.house_id == house_id; });
}

void FitJobs::WaitIdle() {
  MutexLock lock(mutex_);
  while (!stopping_ && !(queue_.empty() && running_id_ == 0)) lock.Wait(changed_);
}

bool FitJobs::WaitNotRunning(int64_t id, std::chrono::milliseconds timeout) {
  MutexLock lock(mutex_);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (running_id_ == id) {
    if (!lock.WaitUntil(changed_, deadline)) return running_id_ != id;
  }
  return true;
}

void FitJobs::Loop() {
  // Below the control steps (nice 10 on this thread only; Linux schedules threads by their
  // own nice value): a fit takes the CPU the steps leave.
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 10);
  MutexLock lock(mutex_);
  for (;;) {
    while (!stopping_ && queue_.empty()) lock.Wait(changed_);
    if (stopping_) return;
    db::FitJobRecord job = queue_.front();
    queue_.pop_front();
    running_id_ = job.id;
    running_house_ = job.house_id;
    cancel_running_ = false;
    lock.Unlock();
    work_(job, cancel_running_);
    lock.Lock();
    running_id_ = 0;
    running_house_.clear();
    changed_.notify_all();
  }
}

}  // namespace heatmpc::service
