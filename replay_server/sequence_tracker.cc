#include "replay_server/sequence_tracker.h"

#include "common/util/check.h"

namespace dtd3::replay {

const uint64_t* SequenceTracker::StateOf(const Claim& claim, uint64_t writer, bool* conflicting) const {
  *conflicting = false;
  const auto owner = owners_.find(claim);
  if (owner == owners_.end()) return nullptr;
  if (writer == 0 || owner->second.writer == 0 || owner->second.writer == writer) return &owner->second.last;
  *conflicting = true;
  const auto other = others_.find({claim, writer});
  return other == others_.end() ? nullptr : &other->second;
}

SequenceTracker::Result SequenceTracker::Check(uint32_t actor_id, uint64_t incarnation, uint64_t seq_no,
                                               uint64_t writer) const {
  bool conflicting = false;
  const uint64_t* last = StateOf({actor_id, incarnation}, writer, &conflicting);
  Result r;
  r.conflicting = conflicting;
  if (last == nullptr) {
    r.first = true;
    // A sender's first batch should be 0; a later one means we joined late
    // or lost its first batches.
    if (seq_no > 0) {
      r.verdict = Verdict::kGap;
      r.missing = seq_no;
    }
    return r;
  }
  if (seq_no <= *last) {
    r.verdict = Verdict::kDuplicate;
  } else if (seq_no - *last > kMaxJump) {
    r.verdict = Verdict::kImplausible;
  } else if (seq_no > *last + 1) {
    r.verdict = Verdict::kGap;
    r.missing = seq_no - *last - 1;
  }
  return r;
}

void SequenceTracker::Commit(uint32_t actor_id, uint64_t incarnation, uint64_t seq_no, uint64_t writer) {
  const Result r = Check(actor_id, incarnation, seq_no, writer);
  DTD3_CHECK(!r.rejected()) << "SequenceTracker::Commit of a rejected seq_no " << seq_no << " of actor " << actor_id;
  const Claim claim{actor_id, incarnation};
  if (r.conflicting) {
    others_[{claim, writer}] = seq_no;  // its own state; the owner's does not move
    return;
  }
  if (r.verdict == Verdict::kGap) gaps_ += r.missing;
  Owner& owner = owners_[claim];
  if (owner.writer == 0) owner.writer = writer;  // the first known writer owns the claim
  owner.last = seq_no;
}

std::vector<SequenceTracker::SenderState> SequenceTracker::Export() const {
  std::vector<SenderState> out;
  out.reserve(owners_.size());
  for (const auto& [claim, owner] : owners_) out.push_back({claim.first, claim.second, owner.last});
  return out;
}

void SequenceTracker::Restore(const std::vector<SenderState>& senders, uint64_t gaps) {
  owners_.clear();
  others_.clear();
  for (const SenderState& s : senders) {
    const bool added = owners_.emplace(Claim{s.actor_id, s.incarnation}, Owner{0, s.last_seq_no}).second;
    DTD3_CHECK(added) << "actor " << s.actor_id << " incarnation " << s.incarnation << " listed twice";
  }
  gaps_ = gaps;
}

}  // namespace dtd3::replay
