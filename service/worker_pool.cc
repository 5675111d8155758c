#include "service/worker_pool.h"

#include <future>

namespace heatmpc::service {

WorkerPool::WorkerPool(int threads) {
  for (int i = 0; i < (threads < 1 ? 1 : threads); ++i) threads_.emplace_back([this] { Loop(); });
}

WorkerPool::~WorkerPool() {
  {
    MutexLock lock(mutex_);
    stopping_ = true;
  }
  ready_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::Run(const std::function<void()>& task) {
  std::promise<void> done;
  std::future<void> finished = done.get_future();
  {
    MutexLock lock(mutex_);
    // An exception leaves the worker with the task: it is handed to the caller, so a
    // throwing task neither ends the worker thread (std::terminate) nor leaves Run waiting.
    tasks_.push_back([&task, &done] {
      try {
        task();
        done.set_value();
      } catch (...) {
        done.set_exception(std::current_exception());
      }
    });
  }
  ready_.notify_one();
  finished.get();  // rethrows what the task threw
}

int WorkerPool::queued() const {
  MutexLock lock(mutex_);
  return static_cast<int>(tasks_.size());
}

bool WorkerPool::WouldWaitBeyond(int max_waiting) const {
  MutexLock lock(mutex_);
  const int waiting_after =
      running_ + static_cast<int>(tasks_.size()) + 1 - static_cast<int>(threads_.size());
  return waiting_after > max_waiting;
}

void WorkerPool::Loop() {
  for (;;) {
    std::function<void()> task;
    {
      MutexLock lock(mutex_);
      while (!stopping_ && tasks_.empty()) lock.Wait(ready_);
      if (tasks_.empty()) return;
      task = std::move(tasks_.front());
      tasks_.pop_front();
      ++running_;
    }
    task();  // never throws: Run's wrapper hands exceptions to the caller
    MutexLock lock(mutex_);
    --running_;
  }
}

}  // namespace heatmpc::service
