// SequenceTracker: per-sender sequence accounting for incoming batches.
// A sender is (actor_id, incarnation); its batches carry seq_no 0, 1, 2, ...
// A jump forward is a gap (batches lost in between: counted, batch kept);
// a number at or below the last one seen is impossible on a reliable
// stream (a duplicate or a forged batch: rejected). Not thread-safe.
#ifndef DTD3_REPLAY_SERVER_SEQUENCE_TRACKER_H_
#define DTD3_REPLAY_SERVER_SEQUENCE_TRACKER_H_

#include <cstdint>
#include <map>
#include <utility>

namespace dtd3::replay {

class SequenceTracker {
 public:
  enum class Verdict { kOk, kGap, kImpossible };
  struct Result {
    Verdict verdict = Verdict::kOk;
    uint64_t missing = 0;  // batches skipped, for kGap
  };
  // O(log senders).
  Result Check(uint32_t actor_id, uint64_t incarnation, uint64_t seq_no);
  uint64_t gaps() const { return gaps_; }  // batches missing, all senders
  uint64_t senders() const { return last_.size(); }

 private:
  std::map<std::pair<uint32_t, uint64_t>, uint64_t> last_;
  uint64_t gaps_ = 0;
};

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_SEQUENCE_TRACKER_H_
