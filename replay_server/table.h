// Table: the replay table of one replay server. A fixed-capacity FIFO ring of
// transitions (transition.h), a selector that decides what a sample returns
// (uniform or prioritized, selectors/), and a rate limiter that decides when
// sampling and inserting may proceed (rate_limiter.h). It is built from
// these parts (TableParts, as Reverb's Table takes its selector and rate
// limiter) and knows no configuration schema: replay_config.h's
// TablePartsFrom translates a ReplayConfig into them, once, in the
// service's builder.
//
//   actors --InsertBatch--> [ring of capacity items, oldest evicted first]
//   learner <--SampleBatch-- keys, importance weights, copies of the items
//   learner --UpdatePriorities(keys, td_errors)--> selector
//
// Storage: one preallocated struct-of-arrays ring (obs, action, reward, cost,
// next_obs, flags, metadata), BytesPerTransition() * capacity bytes, plus the
// selector (~50 bytes per slot for prioritized). Nothing is allocated per call.
//
// Keys: the i-th item ever inserted gets key first_key + i, unique for the
// table's lifetime; its slot is i % capacity. The live keys are exactly
// [next_key - size, next_key). A priority update for any other key (its slot
// has been overwritten, or it was never issued) is ignored and counted in
// stale_priority_updates.
//
// Sampling: batch_size independent draws with replacement from the selector.
// Importance weights w_i = (N * P(i))^-beta, N = current size, divided by the
// largest w in the same batch (Schaul et al. 2016, Alg. 1), so the largest
// weight of every batch is 1 and the normalisation needs no global minimum
// priority. beta rises linearly from beta_start to beta_end over the first
// beta_anneal_samples sampled items (counting every item of every batch; the
// value for a batch is taken at the count before it). Uniform sampling gives
// weights of 1.
//
// Priorities: new items get the priorities the producer gave or, without any,
// the largest priority present (1.0 in an empty table), so they are sampled
// soon. UpdatePriorities sets p = |td_error| + priority_eps (alpha is applied
// by the selector).
//
// Threading: every public method is safe to call from any number of threads
// (DDS listener threads insert while the learner's requests sample). One
// mutex guards everything, including the rate limiter; data copies happen
// under it (a 128-item insert of 44-dim observations is ~50 KB).
// Blocking: SampleBatch waits for the rate limiter; InsertBatch waits only if
// TableOptions::rate_limit_inserts. Both take a timeout (kDeadlineExceeded
// when it passes, <= 0 means do not wait) and return kCancelled once Close()
// was called, waking any waiter.
// Errors: bad input (wrong shape, NaN or infinite values, negative
// priorities, a batch larger than capacity, null buffers) is rejected whole
// with kInvalidArgument naming the item and field, counted, and never stored.
// Costs: InsertBatch O(n (bytes + log capacity)), SampleBatch O(n (bytes +
// log capacity)), UpdatePriorities O(n log capacity), Stats O(1).
//
// Snapshots (snapshot.h writes them to disk): Export copies the table as it
// was at one instant while inserts, samples and updates go on. It takes the
// lock once to record the instant (counters, key counter, rng) and then
// copies the ring in chunks of kExportChunkSlots slots, one lock hold each
// (~1 ms at 44-dim observations); an insert or a priority update that is
// about to change a slot the export has not copied yet first copies that
// slot's old contents into the export (copy-on-write), so the copy is
// exactly the state at the instant. Memory: one more copy of the stored
// items while it runs. Restore puts such a state into a fresh table.
#ifndef DTD3_REPLAY_SERVER_TABLE_H_
#define DTD3_REPLAY_SERVER_TABLE_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/util/mutex.h"
#include "replay_server/rate_limiter.h"
#include "replay_server/selectors/selector.h"
#include "replay_server/status.h"
#include "replay_server/transition.h"
#include "replay_server/zeroed_allocator.h"

namespace dtd3::replay {

using Key = uint64_t;

struct TableOptions {
  // True: inserts wait for the rate limiter too (actors slow down when the
  // learner lags; exact samples-per-insert, for reproducibility). False:
  // inserts never wait and only the learner is limited.
  // TODO(lead): wants a ReplayConfig field (e.g. `rate_limit_inserts`).
  bool rate_limit_inserts = false;
  // The first key handed out. A restarted server should start above every key
  // a learner may still hold (e.g. wall-clock nanoseconds), so that updates
  // meant for the previous incarnation's items count as stale.
  Key first_key = 0;
};

// Importance sampling and priorities (see the header comment).
struct SamplingSettings {
  double beta_start = 1.0;          // in [0, 1]
  double beta_end = 1.0;            // in [0, 1]
  int64_t beta_anneal_samples = 0;  // >= 0; 0: beta_end from the start
  double priority_eps = 1e-6;       // > 0: p = |td_error| + priority_eps
  uint64_t seed = 0;                // of the sampling Rng
};

// What a Table is made of. CHECKed by the constructor: capacity in
// [1, 2^31), a selector, limiter params RateLimiter accepts, settings in
// their ranges.
struct TableParts {
  int64_t capacity = 0;
  std::unique_ptr<ItemSelector> selector;  // over slots [0, capacity), empty
  RateLimiter::Params limiter;
  SamplingSettings sampling;
};

// Caller-owned output of SampleBatch; every pointer non-null except
// `probabilities`, every array at least batch_size long.
struct SampleOutput {
  MutableTransitionSpan transitions;
  Key* keys = nullptr;
  float* weights = nullptr;         // importance weights, max 1 per batch
  double* probabilities = nullptr;  // P(i) at the draw; optional
};

// Owning buffers for SampleBatch (allocate once, reuse).
class SampleBuffers {
 public:
  SampleBuffers(int64_t batch_size, TransitionShape shape);
  SampleOutput Output();
  TransitionBatch transitions;
  std::vector<Key> keys;
  std::vector<float> weights;
  std::vector<double> probabilities;
};

struct TableStats {
  int64_t capacity = 0;
  int64_t size = 0;
  int64_t inserts = 0;                    // items stored, ever
  int64_t samples = 0;                    // items sampled, ever (with repetitions)
  int64_t evictions = 0;                  // items overwritten by newer ones
  int64_t priority_updates = 0;           // applied
  int64_t stale_priority_updates = 0;     // ignored: key not live
  int64_t rejected_inserts = 0;           // items in rejected InsertBatch calls
  int64_t rejected_priority_updates = 0;  // items in rejected UpdatePriorities calls
  double beta = 0.0;                      // for the next sample
  double max_priority = 0.0;              // what a new item would get
  double rate_limiter_diff = 0.0;         // inserts * samples_per_insert - samples
  int64_t insert_headroom = 0;            // RateLimiter::InsertHeadroom (kUnlimited if no ratio)
  Key next_key = 0;
  bool closed = false;
};

// A table's whole state at one instant: what Export fills and Restore takes.
// Items and priorities are indexed by slot, for slots [0, size): the table
// never deletes, so the present slots are always exactly 0 .. size - 1.
struct TableState {
  TransitionShape shape;
  int64_t capacity = 0;
  bool prioritized = false;  // the selector's (ItemSelector::prioritized)
  double alpha = 0.0;        // ... and its alpha
  Key key_base = 0;  // key of the first item ever stored in slot 0
  Key next_key = 0;
  int64_t head = 0;  // slot of next_key
  int64_t size = 0;
  std::string rng_state;  // the sampling Rng, as written by operator<<
  TableStats counters;    // only the counter fields (inserts ... rejected_priority_updates)
  RateLimiter::Counters limiter;
  TransitionBatch items;           // at least `size` rows; rows past `size` are unused
  std::vector<double> priorities;  // `size` raw priorities (PRIORITIZED); empty for UNIFORM
};

// What one Export cost the table's users.
struct ExportStats {
  int64_t items = 0;
  int64_t lock_holds = 0;         // the instant plus one per chunk
  int64_t copied_by_writers = 0;  // slots an insert or update copied before changing them
  double longest_hold_ms = 0.0;   // longest time Export held the table lock
  double total_hold_ms = 0.0;     // all of them together
  double total_ms = 0.0;
};

class Table {
 public:
  // Slots Export copies per lock hold: 4096 * 382 bytes (44-dim obs) is
  // 1.5 MB, a few hundred microseconds of memcpy.
  static constexpr int64_t kExportChunkSlots = 4096;

  // CHECKs `parts` (above) and shape (dims > 0). Allocates everything.
  Table(TableParts parts, TransitionShape shape, TableOptions options = {});
  ~Table();
  Table(const Table&) = delete;
  Table& operator=(const Table&) = delete;

  // Stores items.size transitions, evicting the oldest when full. priorities:
  // items.size values (finite, >= 0), or null for the current max priority.
  // keys_out: items.size keys, or null. All or nothing. on_stored, if set,
  // runs under the table's lock once the batch is stored, so that state
  // kept beside the table (the service's sequence tracker) changes
  // atomically with it and an Export sees both or neither; it must be quick
  // and must not call the table.
  Status InsertBatch(const TransitionSpan& items, const double* priorities, std::chrono::nanoseconds timeout,
                     Key* keys_out, const std::function<void()>& on_stored = {});

  // Waits (up to timeout) for the rate limiter, then draws batch_size items
  // and fills `out`.
  Status SampleBatch(int64_t batch_size, std::chrono::nanoseconds timeout, const SampleOutput& out);

  // p = |td_errors[i]| + priority_eps for every live keys[i]; stale keys are
  // counted and skipped (num_stale_out, if non-null, gets their number). A
  // non-finite td_error rejects the whole call. Duplicates: the last wins.
  Status UpdatePriorities(const Key* keys, const double* td_errors, int64_t n, int64_t* num_stale_out = nullptr);

  // Wakes every waiter with kCancelled; later inserts, samples and updates
  // return kCancelled. Idempotent.
  void Close();

  // Fills `out` with the table's state at one instant (see the header
  // comment); at_capture, if set, runs under the lock at that instant (the
  // service copies its sequence tracker there; quick, must not call the
  // table). Never blocks inserts or samples for longer than one chunk's
  // copy; allocates `out` outside the lock. One Export at a time (CHECK).
  // Works on a closed table. O(size * bytes). between_chunks, if set, runs
  // without the lock after each chunk (tests interleave writes with it).
  ExportStats Export(TableState* out, const std::function<void()>& at_capture = {},
                     int64_t chunk_slots = kExportChunkSlots, const std::function<void()>& between_chunks = {});

  // Loads `state` into this table, which must be fresh (nothing inserted,
  // not closed) and built from the same shape, capacity, selector kind and alpha;
  // afterwards sampling, updates and keys continue exactly as in the table
  // that was exported (same seed, same calls, same results). Returns
  // kFailedPrecondition naming the first mismatch, kInvalidArgument for an
  // inconsistent state (sizes, counters, non-finite values), leaving the
  // table untouched in both cases. O(size * bytes).
  Status Restore(const TableState& state);

  // Maps in the whole ring now (its zeroed pages), so that inserts never
  // wait on first-touch page faults and a capacity the host cannot back
  // fails here rather than hours into a run. ResourceExhausted if the
  // kernel refused the memory (the pages mapped so far stay mapped).
  // O(capacity * bytes).
  Status MapInRing();
  // Bytes of the ring (every stored column at capacity).
  int64_t RingBytes() const { return capacity_ * shape_.BytesPerTransition(); }

  TableStats Stats() const;
  // Whether `key` is stored now, and its probability of being sampled (0 if
  // not live). For tests and diagnostics. O(1).
  bool Contains(Key key) const;
  double Probability(Key key) const;

  const TransitionShape& shape() const { return shape_; }
  int64_t capacity() const { return capacity_; }
  bool prioritized() const { return prioritized_; }
  double alpha() const { return alpha_; }

 private:
  using Lock = util::UniqueLock;

  bool IsLive(const Lock& lock, Key key) const REQUIRES(mu_);
  int64_t SlotOf(Key key) const REQUIRES(mu_);
  double Beta(const Lock& lock) const REQUIRES(mu_);
  void CopyIn(const TransitionSpan& items, int64_t from, int64_t slot, int64_t count) REQUIRES(mu_);
  // Maps in slots [prefaulted_slots_, end) of every column and moves the
  // mark to `end`; false if the kernel refused some of it (ENOMEM).
  bool PrefaultSlots(int64_t end) REQUIRES(mu_);
  void CopyOut(int64_t slot, const MutableTransitionSpan& out, int64_t index) const REQUIRES(mu_);
  // Slots [slot, slot + rows) into out's rows [index, index + rows).
  void CopyOutRows(int64_t slot, const MutableTransitionSpan& out, int64_t index, int64_t rows) const REQUIRES(mu_);
  void CountRejectedInserts(int64_t n);
  // Export's copy-on-write: copies the uncopied slots of [begin, begin +
  // count) into the running export (no-op without one).
  void PreserveForExport(const Lock& lock, int64_t begin, int64_t count) REQUIRES(mu_);

  const SamplingSettings sampling_;
  const TransitionShape shape_;
  const TableOptions options_;
  const int64_t capacity_;
  const bool prioritized_;  // the selector's, fixed at construction
  const double alpha_;

  mutable util::Mutex mu_;
  // Its counters are GUARDED_BY mu_ inside it (it holds a pointer to mu_ and
  // CHECKs that every lock it is handed holds it); params() is immutable.
  RateLimiter limiter_;
  std::unique_ptr<ItemSelector> selector_ GUARDED_BY(mu_);
  Rng rng_ GUARDED_BY(mu_);
  std::vector<double> weight_scratch_ GUARDED_BY(mu_);  // grows to the largest batch

  // The ring, struct of arrays, one column per stored field
  // (DTD3_TRANSITION_STORED_FIELDS: obs_, action_, ..., policy_version_);
  // slot s of obs is obs_[s * obs_dim, ...). Zero pages until written
  // (zeroed_allocator.h): a large empty table starts at once and takes
  // memory as it fills.
#define DTD3_X(name, type, width) ZeroedVector<type> name##_ GUARDED_BY(mu_);
  DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X

  // Slots [0, prefaulted_slots_) are mapped in; CopyIn keeps the filling
  // ring kPrefaultBytes ahead of its writes (PrefaultZeroed).
  int64_t prefaulted_slots_ GUARDED_BY(mu_) = 0;

  Key key_base_ GUARDED_BY(mu_);  // key of slot 0's first item
  Key next_key_ GUARDED_BY(mu_);
  int64_t head_ GUARDED_BY(mu_) = 0;  // slot of next_key_
  int64_t size_ GUARDED_BY(mu_) = 0;
  bool closed_ GUARDED_BY(mu_) = false;
  TableStats counters_ GUARDED_BY(mu_);  // only the counter fields are used

  // The running Export, if any.
  TableState* export_ GUARDED_BY(mu_) = nullptr;
  int64_t export_size_ GUARDED_BY(mu_) = 0;             // slots [0, export_size_) are copied
  std::vector<uint8_t> export_copied_ GUARDED_BY(mu_);  // slot -> 1 once copied
  int64_t export_copied_by_writers_ GUARDED_BY(mu_) = 0;
};

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_TABLE_H_
