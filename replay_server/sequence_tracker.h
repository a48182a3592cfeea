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
    uint64_t missing = 0;  // batches skipped, for kGap
    // Not to be stored (kDuplicate or kImplausible).
    bool rejected() const { return verdict == Verdict::kDuplicate || verdict == Verdict::kImplausible; }
  };

  // O(log senders). Changes nothing. A sender's first batch is kOk at 0 and
  // a kGap of seq_no otherwise (we joined late), however large.
  Result Check(uint32_t actor_id, uint64_t incarnation, uint64_t seq_no) const;
  // Records a stored batch that Check did not reject (check failure
  // otherwise): the sender's last number becomes seq_no and a gap is added
  // to gaps(). O(log senders).
  void Commit(uint32_t actor_id, uint64_t incarnation, uint64_t seq_no);

  struct SenderState {
    uint32_t actor_id = 0;
    uint64_t incarnation = 0;
    uint64_t last_seq_no = 0;  // last batch stored
    bool operator==(const SenderState& o) const {
      return actor_id == o.actor_id && incarnation == o.incarnation && last_seq_no == o.last_seq_no;
    }
  };
  // Every sender's state, ordered by (actor_id, incarnation). O(senders).
  std::vector<SenderState> Export() const;
  // Replaces all state with `senders` and `gaps`; a sender listed twice is
  // a CHECK failure (snapshot.cc refuses such a file first). O(senders log).
  void Restore(const std::vector<SenderState>& senders, uint64_t gaps);

  uint64_t gaps() const { return gaps_; }  // batches missing, all senders
  uint64_t senders() const { return last_.size(); }

 private:
  std::map<std::pair<uint32_t, uint64_t>, uint64_t> last_;
  uint64_t gaps_ = 0;
};

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_SEQUENCE_TRACKER_H_
