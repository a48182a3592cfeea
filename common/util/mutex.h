// The project's mutex and locks, annotated for Clang's thread-safety
// analysis (common/util/thread_annotations.h): a std::mutex the compiler can
// reason about. Mutex is the capability; MutexLock holds it for a scope (a
// lock_guard); UniqueLock can release and re-take it and is what a CondVar
// waits with.
#ifndef DTD3_COMMON_UTIL_MUTEX_H_
#define DTD3_COMMON_UTIL_MUTEX_H_

#include <chrono>
#include <condition_variable>
#include <mutex>

#include "common/util/thread_annotations.h"

namespace dtd3::util {

class CAPABILITY("mutex") Mutex {
 public:
  Mutex() = default;
  Mutex(const Mutex&) = delete;
  Mutex& operator=(const Mutex&) = delete;
  void lock() ACQUIRE() { mu_.lock(); }
  void unlock() RELEASE() { mu_.unlock(); }
  bool try_lock() TRY_ACQUIRE(true) { return mu_.try_lock(); }

 private:
  std::mutex mu_;
};

// Holds `mu` from construction to destruction.
class SCOPED_CAPABILITY MutexLock {
 public:
  explicit MutexLock(Mutex& mu) ACQUIRE(mu) : mu_(mu) { mu_.lock(); }
  ~MutexLock() RELEASE() { mu_.unlock(); }
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

 private:
  Mutex& mu_;
};

// Holds `mu` from construction to destruction, except between unlock() and
// lock(); a CondVar releases it while waiting. owns_lock() and mutex() let a
// callee check that it was handed a lock on the right mutex.
class SCOPED_CAPABILITY UniqueLock {
 public:
  explicit UniqueLock(Mutex& mu) ACQUIRE(mu) : mu_(&mu) {
    mu_->lock();
    owns_ = true;
  }
  ~UniqueLock() RELEASE() {
    if (owns_) mu_->unlock();
  }
  UniqueLock(const UniqueLock&) = delete;
  UniqueLock& operator=(const UniqueLock&) = delete;
  void lock() ACQUIRE() {
    mu_->lock();
    owns_ = true;
  }
  void unlock() RELEASE() {
    owns_ = false;
    mu_->unlock();
  }
  bool owns_lock() const { return owns_; }
  const Mutex* mutex() const { return mu_; }

 private:
  Mutex* mu_;
  bool owns_ = false;
};

// A condition variable waited on with a UniqueLock (std::condition_variable
// only takes std::unique_lock<std::mutex>).
class CondVar {
 public:
  // The lock is released while waiting and held again on return.
  template <typename Clock, typename Duration>
  std::cv_status WaitUntil(UniqueLock& lock, const std::chrono::time_point<Clock, Duration>& deadline) {
    return cv_.wait_until(lock, deadline);
  }
  void Wait(UniqueLock& lock) { cv_.wait(lock); }
  void NotifyOne() { cv_.notify_one(); }
  void NotifyAll() { cv_.notify_all(); }

 private:
  std::condition_variable_any cv_;
};

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_MUTEX_H_
