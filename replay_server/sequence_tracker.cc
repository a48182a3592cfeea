#include "replay_server/sequence_tracker.h"

#include "common/util/check.h"

namespace dtd3::replay {

SequenceTracker::Result SequenceTracker::Check(uint32_t actor_id, uint64_t incarnation, uint64_t seq_no) const {
  const auto it = last_.find(std::make_pair(actor_id, incarnation));
  if (it == last_.end()) {
    // A sender's first batch should be 0; a later one means we joined late
    // or lost its first batches.
    if (seq_no > 0) return {Verdict::kGap, seq_no};
    return {};
  }
  if (seq_no <= it->second) return {Verdict::kDuplicate, 0};
  if (seq_no - it->second > kMaxJump) return {Verdict::kImplausible, 0};
  if (seq_no > it->second + 1) return {Verdict::kGap, seq_no - it->second - 1};
  return {};
}

void SequenceTracker::Commit(uint32_t actor_id, uint64_t incarnation, uint64_t seq_no) {
  const Result r = Check(actor_id, incarnation, seq_no);
  DTD3_CHECK(!r.rejected()) << "SequenceTracker::Commit of a rejected seq_no " << seq_no << " of actor " << actor_id;
  if (r.verdict == Verdict::kGap) gaps_ += r.missing;
  last_[std::make_pair(actor_id, incarnation)] = seq_no;
}

std::vector<SequenceTracker::SenderState> SequenceTracker::Export() const {
  std::vector<SenderState> out;
  out.reserve(last_.size());
  for (const auto& [sender, last] : last_) out.push_back({sender.first, sender.second, last});
  return out;
}

void SequenceTracker::Restore(const std::vector<SenderState>& senders, uint64_t gaps) {
  last_.clear();
  for (const SenderState& s : senders) {
    const bool added = last_.emplace(std::make_pair(s.actor_id, s.incarnation), s.last_seq_no).second;
    DTD3_CHECK(added) << "actor " << s.actor_id << " incarnation " << s.incarnation << " listed twice";
  }
  gaps_ = gaps;
}

}  // namespace dtd3::replay
