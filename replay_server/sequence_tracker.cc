#include "replay_server/sequence_tracker.h"

namespace dtd3::replay {

SequenceTracker::Result SequenceTracker::Check(uint32_t actor_id, uint64_t incarnation, uint64_t seq_no) {
  const auto key = std::make_pair(actor_id, incarnation);
  auto it = last_.find(key);
  Result result;
  if (it == last_.end()) {
    // A sender's first batch should be 0; a later one means we joined late
    // or lost its first batches.
    if (seq_no > 0) {
      result = {Verdict::kGap, seq_no};
      gaps_ += seq_no;
    }
    last_.emplace(key, seq_no);
    return result;
  }
  if (seq_no <= it->second) return {Verdict::kImpossible, 0};
  if (seq_no > it->second + 1) {
    result = {Verdict::kGap, seq_no - it->second - 1};
    gaps_ += result.missing;
  }
  it->second = seq_no;
  return result;
}

}  // namespace dtd3::replay
