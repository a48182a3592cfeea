// InsertCreditGate: whether an actor may run its next tick, from the replay
// server's latest insert credit (wire.idl InsertCredit).
//
// The replay server's rate limiter (replay.samples_per_insert) keeps the
// learner's sampled items within an error buffer of samples_per_insert per
// stored transition. It cannot block inserts without stalling DDS (see
// docs/QOS.md), so it publishes its headroom instead: how many more
// transitions it admits now. Each actor takes an equal share of it
// (headroom / senders), minus the transitions it holds unsent, and pauses
// once that share is used up; the next credit (every ~20 ms) refills it as
// the learner samples. The ratio of updates to env steps is then fixed by
// configuration, whatever the machine's load, instead of by a pacing guess.
//
// No credit, an unlimited one (samples_per_insert 0) or a stale one (the
// replay server gone or restarting) never holds an actor back.
//
// Not thread-safe: the actor's loop owns it. Transport-free.
#ifndef DTD3_ACTOR_INSERT_CREDIT_GATE_H_
#define DTD3_ACTOR_INSERT_CREDIT_GATE_H_

#include <chrono>
#include <cstdint>

namespace dtd3::actor {

class InsertCreditGate {
 public:
  using Clock = std::chrono::steady_clock;
  // Headroom at or above this means "no ratio" (wire.idl).
  static constexpr uint64_t kUnlimitedHeadroom = 1ull << 62;

  explicit InsertCreditGate(std::chrono::milliseconds stale_after = std::chrono::milliseconds(2000))
      : stale_after_(stale_after) {}

  // A credit arrived at `now`. `unsent` is what this actor has produced but
  // not yet handed to DDS (the server has not counted it).
  void OnCredit(uint64_t headroom, uint32_t senders, int64_t unsent, Clock::time_point now);
  // This actor produced `n` more transitions (one per env step).
  void OnProduced(int64_t n) { budget_ -= n; }
  // True unless a fresh, limited credit's share is used up.
  bool MayStep(Clock::time_point now) const;

  bool has_credit() const { return have_credit_; }
  int64_t budget() const { return budget_; }
  bool limited() const { return limited_; }

 private:
  const std::chrono::milliseconds stale_after_;
  bool have_credit_ = false;
  bool limited_ = false;
  int64_t budget_ = 0;
  Clock::time_point received_{};
};

}  // namespace dtd3::actor

#endif  // DTD3_ACTOR_INSERT_CREDIT_GATE_H_
