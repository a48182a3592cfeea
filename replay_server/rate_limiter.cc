#include "replay_server/rate_limiter.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/util/check.h"

namespace dtd3::replay {

namespace {
constexpr std::chrono::nanoseconds kMaxWait = std::chrono::hours(24 * 365 * 100);
}  // namespace

RateLimiter::RateLimiter(util::Mutex* mu, const Params& params) : mu_(mu), params_(params) {
  DTD3_CHECK(mu != nullptr);
  DTD3_CHECK(params.min_size_to_sample >= 1) << "min_size_to_sample " << params.min_size_to_sample;
  DTD3_CHECK(params.samples_per_insert >= 0.0) << "samples_per_insert " << params.samples_per_insert;
  DTD3_CHECK(params.min_diff <= params.max_diff) << "min_diff " << params.min_diff << " max_diff " << params.max_diff;
}

void RateLimiter::CheckLock(const Lock& lock) const {
  DTD3_CHECK(lock.owns_lock() && lock.mutex() == mu_) << "caller must hold the table mutex";
}

bool RateLimiter::CanSampleLocked(int64_t n) const {
  DTD3_CHECK(n > 0) << "n " << n;
  if (inserts_ - deletes_ < params_.min_size_to_sample) return false;
  const double diff = static_cast<double>(inserts_) * params_.samples_per_insert - static_cast<double>(samples_);
  return diff - static_cast<double>(n) >= params_.min_diff;
}

bool RateLimiter::CanInsertLocked(int64_t n) const {
  DTD3_CHECK(n > 0) << "n " << n;
  if (inserts_ + n - deletes_ <= params_.min_size_to_sample) return true;
  const double diff = static_cast<double>(inserts_ + n) * params_.samples_per_insert - static_cast<double>(samples_);
  return diff <= params_.max_diff;
}

bool RateLimiter::CanSample(const Lock& lock, int64_t n) const {
  CheckLock(lock);
  return CanSampleLocked(n);
}

bool RateLimiter::CanInsert(const Lock& lock, int64_t n) const {
  CheckLock(lock);
  return CanInsertLocked(n);
}

Status RateLimiter::Await(Lock& lock, util::CondVar& cv, int* waiters, std::chrono::nanoseconds timeout,
                          bool (RateLimiter::*can)(int64_t) const, int64_t n, const char* what) {
  CheckLock(lock);
  // Saturate so that a huge timeout ("forever") cannot overflow the clock.
  timeout = std::min<std::chrono::nanoseconds>(timeout, kMaxWait);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!cancelled_ && !(this->*can)(n)) {
    if (timeout <= std::chrono::nanoseconds::zero() || std::chrono::steady_clock::now() >= deadline) {
      return Status::DeadlineExceeded(std::string("rate limiter: timeout before the right to ") + what + " " +
                                      std::to_string(n) + " items was acquired");
    }
    ++*waiters;
    cv.WaitUntil(lock, deadline);
    --*waiters;
  }
  if (cancelled_) return Status::Cancelled("rate limiter: table closed");
  return Status::Ok();
}

Status RateLimiter::AwaitCanSample(Lock& lock, int64_t n, std::chrono::nanoseconds timeout) {
  return Await(lock, can_sample_cv_, &sample_waiters_, timeout, &RateLimiter::CanSampleLocked, n, "sample");
}

Status RateLimiter::AwaitCanInsert(Lock& lock, int64_t n, std::chrono::nanoseconds timeout) {
  return Await(lock, can_insert_cv_, &insert_waiters_, timeout, &RateLimiter::CanInsertLocked, n, "insert");
}

void RateLimiter::Notify() {
  // Waiters may wait for different n, so wake them all; each re-checks.
  if (sample_waiters_ > 0) can_sample_cv_.NotifyAll();
  if (insert_waiters_ > 0) can_insert_cv_.NotifyAll();
}

void RateLimiter::RecordInserts(const Lock& lock, int64_t n) {
  CheckLock(lock);
  DTD3_CHECK(n >= 0) << "n " << n;
  inserts_ += n;
  Notify();
}

void RateLimiter::RecordSamples(const Lock& lock, int64_t n) {
  CheckLock(lock);
  DTD3_CHECK(n >= 0) << "n " << n;
  samples_ += n;
  Notify();
}

void RateLimiter::RecordDeletes(const Lock& lock, int64_t n) {
  CheckLock(lock);
  DTD3_CHECK(n >= 0 && deletes_ + n <= inserts_) << "n " << n;
  deletes_ += n;
  Notify();
}

void RateLimiter::Cancel(const Lock& lock) {
  CheckLock(lock);
  cancelled_ = true;
  can_sample_cv_.NotifyAll();
  can_insert_cv_.NotifyAll();
}

bool RateLimiter::cancelled(const Lock& lock) const {
  CheckLock(lock);
  return cancelled_;
}

int64_t RateLimiter::InsertHeadroom(const Lock& lock) const {
  CheckLock(lock);
  if (params_.samples_per_insert <= 0.0) return kUnlimited;
  const int64_t fill = params_.min_size_to_sample - (inserts_ - deletes_);  // filling up is free
  const double room = (params_.max_diff + static_cast<double>(samples_)) / params_.samples_per_insert -
                      static_cast<double>(inserts_);  // diff after n more inserts <= max_diff
  const int64_t ratio = room >= 0 ? static_cast<int64_t>(std::floor(room)) : 0;
  return std::max<int64_t>({0, fill, ratio});
}

double RateLimiter::Diff(const Lock& lock) const {
  CheckLock(lock);
  return static_cast<double>(inserts_) * params_.samples_per_insert - static_cast<double>(samples_);
}

int64_t RateLimiter::size(const Lock& lock) const {
  CheckLock(lock);
  return inserts_ - deletes_;
}

RateLimiter::Counters RateLimiter::counters(const Lock& lock) const {
  CheckLock(lock);
  return {inserts_, samples_, deletes_};
}

void RateLimiter::RestoreCounters(const Lock& lock, const Counters& c) {
  CheckLock(lock);
  DTD3_CHECK(sample_waiters_ == 0 && insert_waiters_ == 0) << "restore while someone waits";
  DTD3_CHECK(c.inserts >= 0 && c.samples >= 0 && c.deletes >= 0 && c.deletes <= c.inserts)
      << "counters inserts " << c.inserts << " samples " << c.samples << " deletes " << c.deletes;
  inserts_ = c.inserts;
  samples_ = c.samples;
  deletes_ = c.deletes;
}

}  // namespace dtd3::replay
