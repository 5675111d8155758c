// Must fail tests/layering/thread_safety.sh's analysis: count_ is written without its mutex.
// The script checks that clang-15 rejects this file before it trusts a pass on service/.
#include "service/thread_annotations.h"

namespace heatmpc::service {

class Counter {
 public:
  void AddLocked() {
    MutexLock lock(mutex_);
    ++count_;
  }
  void AddUnguarded() { ++count_; }  // the analysis: "requires holding mutex 'mutex_'"

 private:
  Mutex mutex_;
  int count_ GUARDED_BY(mutex_) = 0;
};

void Use() {
  Counter counter;
  counter.AddLocked();
  counter.AddUnguarded();
}

}  // namespace heatmpc::service
