#pragma once
// Locks the compiler checks (issue 25). Clang's thread-safety analysis (-Wthread-safety,
// https://clang.llvm.org/docs/ThreadSafetyAnalysis.html) proves at compile time that a field
// marked GUARDED_BY(m) is only touched with m held and that a function marked REQUIRES(m) is
// only called with it held. libstdc++'s std::mutex carries no annotations, so the service's
// locks are these thin wrappers; GCC, which builds the product, ignores the attributes.
// tests/layering/thread_safety.sh runs the analysis over service/ with clang-15 in every test
// run, and shows it rejects an unguarded access.

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <shared_mutex>

#if defined(__clang__)
#define HEATMPC_THREAD_ATTRIBUTE(x) __attribute__((x))
#else
#define HEATMPC_THREAD_ATTRIBUTE(x)
#endif

#define CAPABILITY(x) HEATMPC_THREAD_ATTRIBUTE(capability(x))
#define SCOPED_CAPABILITY HEATMPC_THREAD_ATTRIBUTE(scoped_lockable)
#define GUARDED_BY(x) HEATMPC_THREAD_ATTRIBUTE(guarded_by(x))
#define REQUIRES(...) HEATMPC_THREAD_ATTRIBUTE(requires_capability(__VA_ARGS__))
#define ACQUIRE(...) HEATMPC_THREAD_ATTRIBUTE(acquire_capability(__VA_ARGS__))
#define ACQUIRE_SHARED(...) HEATMPC_THREAD_ATTRIBUTE(acquire_shared_capability(__VA_ARGS__))
#define RELEASE(...) HEATMPC_THREAD_ATTRIBUTE(release_capability(__VA_ARGS__))
#define RELEASE_SHARED(...) HEATMPC_THREAD_ATTRIBUTE(release_shared_capability(__VA_ARGS__))

namespace heatmpc::service {

class CAPABILITY("mutex") Mutex {
 public:
  void lock() ACQUIRE() { mutex_.lock(); }
  void unlock() RELEASE() { mutex_.unlock(); }

 private:
  friend class MutexLock;
  std::mutex mutex_;
};

class CAPABILITY("shared_mutex") SharedMutex {
 public:
  void lock() ACQUIRE() { mutex_.lock(); }
  void unlock() RELEASE() { mutex_.unlock(); }
  void lock_shared() ACQUIRE_SHARED() { mutex_.lock_shared(); }
  void unlock_shared() RELEASE_SHARED() { mutex_.unlock_shared(); }

 private:
  std::shared_mutex mutex_;
};

// Holds a Mutex for its scope (std::lock_guard), and can wait on a condition variable.
// Waits take no predicate: a lambda is a function of its own to the analysis, which would
// not see the lock held inside it, so callers loop on their condition in the locked scope.
class SCOPED_CAPABILITY MutexLock {
 public:
  explicit MutexLock(Mutex& mutex) ACQUIRE(mutex) : lock_(mutex.mutex_) {}
  ~MutexLock() RELEASE() {}
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

  // Lets go of the mutex for a stretch of work that must not hold it (a solve, a fit), and
  // takes it again; the analysis checks nothing guarded is touched in between.
  void Unlock() RELEASE() { lock_.unlock(); }
  void Lock() ACQUIRE() { lock_.lock(); }

  // Releases the mutex while waiting; holds it again when it returns (spurious wake-ups
  // included: loop on the condition).
  void Wait(std::condition_variable& cv) { cv.wait(lock_); }
  // As Wait, until deadline at the latest; false once the deadline has passed.
  bool WaitUntil(std::condition_variable& cv, std::chrono::steady_clock::time_point deadline) {
    return cv.wait_until(lock_, deadline) == std::cv_status::no_timeout;
  }

 private:
  std::unique_lock<std::mutex> lock_;
};

// Holds a SharedMutex exclusively (writers) or shared (readers) for its scope.
class SCOPED_CAPABILITY WriterLock {
 public:
  explicit WriterLock(SharedMutex& mutex) ACQUIRE(mutex) : mutex_(mutex) { mutex_.lock(); }
  ~WriterLock() RELEASE() { mutex_.unlock(); }
  WriterLock(const WriterLock&) = delete;
  WriterLock& operator=(const WriterLock&) = delete;

 private:
  SharedMutex& mutex_;
};

class SCOPED_CAPABILITY ReaderLock {
 public:
  explicit ReaderLock(SharedMutex& mutex) ACQUIRE_SHARED(mutex) : mutex_(mutex) {
    mutex_.lock_shared();
  }
  ~ReaderLock() RELEASE() { mutex_.unlock_shared(); }
  ReaderLock(const ReaderLock&) = delete;
  ReaderLock& operator=(const ReaderLock&) = delete;

 private:
  SharedMutex& mutex_;
};

}  // namespace heatmpc::service
