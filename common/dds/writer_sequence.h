// WriterSequence: per-DDS-writer sequence state of a stream with many
// senders (the actors' episode reports at the learner), keyed by the writer
// the sample came from (dds::WriterKey), not by the sender id the message
// claims (docs/SECURITY.md, "Sender identity"). A number at or below the
// writer's last one is a duplicate: a writer re-sends its history to a
// reader it rematches after a lease expiry, and a report counted twice
// would count its episode's cost twice in the Lagrange multiplier's
// estimate. Another writer claiming the same sender id has a state of its
// own, so a forged number far ahead cannot make the genuine sender's later
// reports look like duplicates.
//
// Bounded: at most `max_writers` states; past that, the longest-silent
// writer's state is dropped (a writer gone that long is not coming back).
// Not thread-safe: one reader loop owns it. Transport-free.
#ifndef DTD3_COMMON_DDS_WRITER_SEQUENCE_H_
#define DTD3_COMMON_DDS_WRITER_SEQUENCE_H_

#include <cstddef>
#include <cstdint>
#include <unordered_map>

namespace dtd3::dds {

class WriterSequence {
 public:
  explicit WriterSequence(size_t max_writers = 4096) : max_writers_(max_writers) {}

  // True if `seq_no` is new for `writer` (it then becomes its last number);
  // false for a duplicate (counted).
  bool Offer(uint64_t writer, uint64_t seq_no) {
    ++clock_;
    auto it = states_.find(writer);
    if (it == states_.end()) {
      if (states_.size() >= max_writers_) DropLongestSilent();
      states_.emplace(writer, State{seq_no, clock_});
      return true;
    }
    it->second.heard = clock_;
    if (seq_no <= it->second.last) {
      ++duplicates_;
      return false;
    }
    it->second.last = seq_no;
    return true;
  }

  uint64_t duplicates() const { return duplicates_; }
  size_t writers() const { return states_.size(); }

 private:
  struct State {
    uint64_t last;
    uint64_t heard;  // clock_ at its last sample
  };
  void DropLongestSilent() {
    auto oldest = states_.begin();
    for (auto it = states_.begin(); it != states_.end(); ++it) {
      if (it->second.heard < oldest->second.heard) oldest = it;
    }
    states_.erase(oldest);
  }

  size_t max_writers_;
  std::unordered_map<uint64_t, State> states_;
  uint64_t clock_ = 0;
  uint64_t duplicates_ = 0;
};

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_WRITER_SEQUENCE_H_
