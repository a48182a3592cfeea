// SequenceTracker: per-sender sequence accounting for incoming batches.
// A sender is (actor_id, incarnation); its batches carry seq_no 0, 1, 2, ...
// A jump forward is a gap (batches lost in between: counted, batch kept).
// A number at or below the last one stored is a duplicate: the batch is
// already in the table (Fast DDS resends a writer's history to a reader it
// rematches, e.g. after an outage longer than the lease), or it is forged;
// either way it is dropped, and counted apart from the rejects. A jump of
// more than kMaxJump batches past the last one is a forged or confused
// number: rejected, so it cannot move the sender's state far ahead and
// lock its genuine batches out.
//
// Whose state a batch moves is decided by the DDS writer that sent it, not
// by the identity the batch claims: the first writer to use a claimed
// (actor_id, incarnation) owns that sender's state; another writer making
// the same claim (a forger, or a confused second process) is a conflicting
// claim with a state of its own, so it can neither lock the owner's batches
// out by sending numbers far ahead nor have them counted as duplicates.
// Writer 0 means unknown (callers without DDS): it is taken to be the owner.
// The owner's state is what a snapshot keeps, without the writer; after a
// Restore the first writer to use the claim owns it again.
//
// Two steps, so that only stored batches move the state: Check classifies
// a batch without changing anything; Commit records a batch that was then
// stored (and counts its gap). A batch rejected later (by value checks)
// leaves no trace. Export/Restore carry the state through a replay
// snapshot (snapshot.h). Not thread-safe; concurrent const calls are fine.
#ifndef DTD3_REPLAY_SERVER_SEQUENCE_TRACKER_H_
#define DTD3_REPLAY_SERVER_SEQUENCE_TRACKER_H_

#include <cstdint>
#include <map>
#include <utility>
#include <vector>

namespace dtd3::replay {

class SequenceTracker {
 public:
  // About 64 M transitions at 64 per batch: no real loss on a reliable
  // stream is that long.
  static constexpr uint64_t kMaxJump = uint64_t{1} << 20;

  enum class Verdict { kOk, kGap, kDuplicate, kImplausible };
  struct Result {
    Verdict verdict = Verdict::kOk;
    uint64_t missing = 0;      // batches skipped, for kGap
    bool conflicting = false;  // another writer owns this claimed identity
    bool first = false;        // no state yet for this writer and claim
    // Not to be stored (kDuplicate or kImplausible).
    bool rejected() const { return verdict == Verdict::kDuplicate || verdict == Verdict::kImplausible; }
  };

  // O(log senders). Changes nothing. A sender's first batch is kOk at 0 and
  // a kGap of seq_no otherwise (we joined late), however large.
  // `writer`: the sending DDS writer (dds::WriterKey), 0 if unknown.
  Result Check(uint32_t actor_id, uint64_t incarnation, uint64_t seq_no, uint64_t writer = 0) const;
  // Records a stored batch that Check did not reject (check failure
  // otherwise): the sender's last number becomes seq_no and, for the
  // claim's owner, a gap is added to gaps(); the first writer to use a
  // claim becomes its owner. O(log senders).
  void Commit(uint32_t actor_id, uint64_t incarnation, uint64_t seq_no, uint64_t writer = 0);

  struct SenderState {
    uint32_t actor_id = 0;
    uint64_t incarnation = 0;
    uint64_t last_seq_no = 0;  // last batch stored
    bool operator==(const SenderState& o) const {
      return actor_id == o.actor_id && incarnation == o.incarnation && last_seq_no == o.last_seq_no;
    }
  };
  // Every claimed identity's owner state, ordered by (actor_id,
  // incarnation); conflicting writers' states are not kept. O(senders).
  std::vector<SenderState> Export() const;
  // Replaces all state with `senders` and `gaps`; a sender listed twice is
  // a CHECK failure (snapshot.cc refuses such a file first). O(senders log).
  void Restore(const std::vector<SenderState>& senders, uint64_t gaps);

  uint64_t gaps() const { return gaps_; }  // batches missing, all owners
  uint64_t senders() const { return owners_.size() + others_.size(); }
  uint64_t conflicting_writers() const { return others_.size(); }

 private:
  using Claim = std::pair<uint32_t, uint64_t>;  // (actor_id, incarnation)
  struct Owner {
    uint64_t writer = 0;  // 0: not bound yet (restored, or unknown writers only)
    uint64_t last = 0;
  };
  // The state a batch of `writer` claiming `claim` moves: its owner's, or
  // (conflicting) its own entry in others_ (null when it has none yet).
  const uint64_t* StateOf(const Claim& claim, uint64_t writer, bool* conflicting) const;

  std::map<Claim, Owner> owners_;
  std::map<std::pair<Claim, uint64_t>, uint64_t> others_;  // (claim, writer) -> last
  uint64_t gaps_ = 0;
};

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_SEQUENCE_TRACKER_H_
