// RateLimiter: Reverb's rate limiter. It decides when the table may be
// sampled or inserted into, from three counters: inserts, samples and deletes
// (evictions); size = inserts - deletes.
//
//   diff = inserts * samples_per_insert - samples
//   CanSample(n): size >= min_size_to_sample and diff - n >= min_diff
//   CanInsert(n): size + n <= min_size_to_sample (filling up is free), or
//                 diff + n * samples_per_insert <= max_diff
//
// With samples_per_insert = spi > 0 and error buffer e (replay_config.h,
// TablePartsFrom):
// min_diff = spi * min_size - e, max_diff = spi * min_size + e, so once past
// min size, samples stay within +-e of spi per insert. spi = 0 means no
// ratio: min_diff = -inf, max_diff = +inf (sampling needs only min size,
// inserts never block).
//
// Threading: the limiter has no mutex of its own; it is guarded by the
// table's mutex, given at construction (as in Reverb), so its counters and the
// table contents change atomically together. Every method takes the caller's
// lock on that mutex as proof (CHECKed: owned, same mutex; the counters are
// GUARDED_BY the mutex for the compiler's analysis).
// Blocking: AwaitCanSample/AwaitCanInsert wait on condition variables,
// releasing the lock while waiting, until the condition holds (kOk), the
// timeout passes (kDeadlineExceeded) or Cancel() is called (kCancelled,
// which also wins over a condition that holds). A timeout <= 0 only checks;
// timeouts saturate at 100 years.
// Costs: every call is O(1); Record*() notify waiters only when someone
// waits.
// Errors: n must be > 0 (CHECK; the table validates batch sizes first).
#ifndef DTD3_REPLAY_SERVER_RATE_LIMITER_H_
#define DTD3_REPLAY_SERVER_RATE_LIMITER_H_

#include <chrono>
#include <cstdint>

#include "common/util/mutex.h"
#include "replay_server/status.h"

namespace dtd3::replay {

class RateLimiter {
 public:
  using Lock = util::UniqueLock;

  struct Params {
    double samples_per_insert = 0.0;
    int64_t min_size_to_sample = 1;  // >= 1
    double min_diff = 0.0;
    double max_diff = 0.0;
  };
  // `mu` is the table's mutex; it must outlive the limiter. CHECKs
  // min_size_to_sample >= 1, samples_per_insert >= 0, min_diff <= max_diff.
  RateLimiter(util::Mutex* mu, const Params& params);

  bool CanSample(const Lock& lock, int64_t n) const;
  bool CanInsert(const Lock& lock, int64_t n) const;

  Status AwaitCanSample(Lock& lock, int64_t n, std::chrono::nanoseconds timeout);
  Status AwaitCanInsert(Lock& lock, int64_t n, std::chrono::nanoseconds timeout);

  // Count completed operations; wake waiters whose condition may now hold.
  void RecordInserts(const Lock& lock, int64_t n);
  void RecordSamples(const Lock& lock, int64_t n);
  void RecordDeletes(const Lock& lock, int64_t n);

  // Wakes every waiter with kCancelled; all later Await calls return
  // kCancelled at once. Irreversible.
  void Cancel(const Lock& lock);
  bool cancelled(const Lock& lock) const;

  // How many items CanInsert admits right now: the largest n with
  // CanInsert(n) (0 if none; kUnlimited when samples_per_insert is 0). Actors
  // follow it through the replay server's insert credits, so the limiter
  // paces them without ever blocking an insert.
  static constexpr int64_t kUnlimited = INT64_MAX;
  int64_t InsertHeadroom(const Lock& lock) const;

  // The three counters, for snapshots (replay_server/snapshot.h).
  struct Counters {
    int64_t inserts = 0;
    int64_t samples = 0;
    int64_t deletes = 0;
  };
  Counters counters(const Lock& lock) const;
  // Replaces the counters (restoring a snapshot into a fresh table). CHECKs
  // that nobody waits and that 0 <= deletes <= inserts, samples >= 0; the
  // caller validates a snapshot's values first. Wakes nobody.
  void RestoreCounters(const Lock& lock, const Counters& counters);

  // diff = inserts * samples_per_insert - samples (for status reports).
  double Diff(const Lock& lock) const;
  int64_t size(const Lock& lock) const;
  const Params& params() const { return params_; }

 private:
  // CHECKs that `lock` holds *mu_; the analysis then takes *mu_ as held.
  void CheckLock(const Lock& lock) const ASSERT_CAPABILITY(mu_);
  bool CanSampleLocked(int64_t n) const REQUIRES(mu_);
  bool CanInsertLocked(int64_t n) const REQUIRES(mu_);
  Status Await(Lock& lock, util::CondVar& cv, int* waiters, std::chrono::nanoseconds timeout,
               bool (RateLimiter::*can)(int64_t) const, int64_t n, const char* what);
  void Notify() REQUIRES(mu_);

  util::Mutex* const mu_;
  const Params params_;
  int64_t inserts_ GUARDED_BY(mu_) = 0;
  int64_t samples_ GUARDED_BY(mu_) = 0;
  int64_t deletes_ GUARDED_BY(mu_) = 0;
  bool cancelled_ GUARDED_BY(mu_) = false;
  int sample_waiters_ GUARDED_BY(mu_) = 0;
  int insert_waiters_ GUARDED_BY(mu_) = 0;
  util::CondVar can_sample_cv_;
  util::CondVar can_insert_cv_;
};

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_RATE_LIMITER_H_
