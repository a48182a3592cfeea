// ItemSelector: the policy that picks which stored item a sample returns
// (Reverb's selectors/interface.h). Items are identified by their slot in the
// table's ring, 0 <= slot < capacity; the table maps keys to slots.
//
// Contract for every implementation:
// - Not thread-safe: the table calls it under its mutex.
// - Insert/Update/Delete/Sample are O(1) or O(log n) and never allocate after
//   construction.
// - Priorities are raw (|TD error| + eps, or an actor's estimate): finite and
//   >= 0. The table validates outside input first, so a bad priority, a
//   double insert, or an update/delete of an absent slot is a CHECK failure.
// - Sample() requires Size() > 0 (CHECK).
// - Randomness comes only from the Rng passed in, so a seeded table is
//   reproducible for a fixed sequence of calls.
#ifndef DTD3_REPLAY_SERVER_SELECTORS_SELECTOR_H_
#define DTD3_REPLAY_SERVER_SELECTORS_SELECTOR_H_

#include <cstdint>
#include <random>

namespace dtd3::replay {

using Rng = std::mt19937_64;

// Uniform double in [0, 1) from the top 53 bits; same stream on every
// platform (std::uniform_real_distribution is implementation-defined).
inline double UniformDouble(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; bias <= n / 2^64).
inline int64_t UniformIndex(Rng& rng, int64_t n) {
  return static_cast<int64_t>((static_cast<unsigned __int128>(rng()) * static_cast<uint64_t>(n)) >> 64);
}

class ItemSelector {
 public:
  struct Selection {
    int64_t slot;
    double probability;  // P(slot) at the time of the draw, in (0, 1]
  };

  virtual ~ItemSelector() = default;

  // Adds an absent slot with `priority`.
  virtual void Insert(int64_t slot, double priority) = 0;
  // Changes the priority of a present slot. The table also calls it when a
  // new item overwrites the oldest one in place (the slot stays present).
  virtual void Update(int64_t slot, double priority) = 0;
  // Slots [first, first + n), all absent (`present` false: Insert) or all
  // present (true: Update), get priorities[i], or `fill` when priorities is
  // null: the state that Insert or Update per slot gives, in one call (the
  // table stores a batch as one or two such runs of its ring). A selector
  // may do it in less than n times the work of one (prioritized: O(n + log
  // capacity), not O(n log capacity)).
  virtual void PutRun(int64_t first, int64_t n, const double* priorities, double fill, bool present) {
    for (int64_t i = 0; i < n; ++i) {
      const double p = priorities != nullptr ? priorities[i] : fill;
      if (present) {
        Update(first + i, p);
      } else {
        Insert(first + i, p);
      }
    }
  }
  // Removes a present slot.
  virtual void Delete(int64_t slot) = 0;
  // Draws one present slot (with replacement).
  virtual Selection Sample(Rng& rng) = 0;
  // Probability that Sample() returns `slot` now (0 if absent).
  virtual double Probability(int64_t slot) const = 0;
  // Priority to give new items when the producer sent none: the largest
  // priority among present items (1.0 when empty, or when the selector
  // ignores priorities).
  virtual double MaxPriority() const = 0;
  // Raw priority of a present slot as last set (snapshots save it; 1.0 for
  // a selector that ignores priorities), 0 if absent. O(1).
  virtual double Priority(int64_t slot) const = 0;
  virtual int64_t Size() const = 0;
  virtual void Clear() = 0;
  // What a snapshot records of the selector, so that a table refuses to
  // restore one made with another: whether it samples by priority, and its
  // exponent alpha (0 when it does not).
  virtual bool prioritized() const = 0;
  virtual double alpha() const = 0;
};

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_SELECTORS_SELECTOR_H_
