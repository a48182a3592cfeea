// SourcePin: which DDS writer a stream with one legitimate sender is taken
// from, decided by DDS identity (dds::WriterKey of the sample), not by what
// the message claims (docs/SECURITY.md, "Sender identity"). Used for the
// replay server's insert credits at an actor, the learner's sample
// requests and priority updates at the replay server, and the replay
// server's sample batches at the learner.
//
// The first writer heard is pinned. A sample of any other writer is refused
// while the pinned one is live; once the pinned writer has been silent for
// `takeover_after` (the sender restarted: a new process has a new writer),
// the next writer heard is pinned instead. So a second writer on the topic,
// whatever its messages claim, cannot steer the stream while the genuine
// sender is running. What it does not do: tell a genuine sender from a
// forger that was there first, or that speaks while the genuine one is
// down (only DDS Security authenticates writers).
//
// A restarted sender can speak before `takeover_after` has passed since its
// old writer's last sample. For request/reply streams a refused sample
// would then be lost (a learner re-issues an unanswered request only after
// 30 s), so HeldSamples keeps the refused samples of other writers, a few
// per stream, and hands a writer's back when it takes over.
//
// Time is when each sample reached the reader (the services pass DDS's
// reception timestamp, dds::TypedReader::Take), not when the reader loop
// takes it: a loop that pauses (a loaded machine) and then takes a backlog
// must not see the pinned writer as silent.
//
// Not thread-safe: one reader loop owns it. Transport-free.
#ifndef DTD3_COMMON_DDS_SOURCE_PIN_H_
#define DTD3_COMMON_DDS_SOURCE_PIN_H_

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <utility>
#include <vector>

namespace dtd3::dds {

class SourcePin {
 public:
  enum class Verdict {
    kPinned,       // the pinned writer: take it
    kNewlyPinned,  // the first writer, or one taking over from a silent one: take it
    kOtherWriter,  // another writer while the pinned one is live: refuse it
  };

  explicit SourcePin(std::chrono::milliseconds takeover_after) : takeover_after_(takeover_after) {}

  // A sample of `writer` arrived at `now` (any one clock, e.g. nanoseconds
  // of wall-clock time).
  Verdict Offer(uint64_t writer, std::chrono::nanoseconds now) {
    if (has_pin_ && writer == pinned_) {
      last_heard_ = now;
      return Verdict::kPinned;
    }
    if (has_pin_ && now - last_heard_ < takeover_after_) {
      ++refused_;
      return Verdict::kOtherWriter;
    }
    if (has_pin_) ++takeovers_;
    has_pin_ = true;
    pinned_ = writer;
    last_heard_ = now;
    return Verdict::kNewlyPinned;
  }

  bool has_pin() const { return has_pin_; }
  uint64_t pinned() const { return pinned_; }
  // Samples refused as another writer's, and changes of the pinned writer.
  uint64_t refused() const { return refused_; }
  uint64_t takeovers() const { return takeovers_; }

 private:
  const std::chrono::milliseconds takeover_after_;
  bool has_pin_ = false;
  uint64_t pinned_ = 0;
  std::chrono::nanoseconds last_heard_{0};
  uint64_t refused_ = 0;
  uint64_t takeovers_ = 0;
};

// The last `capacity` samples refused by a SourcePin, with their writers.
template <typename T>
class HeldSamples {
 public:
  explicit HeldSamples(size_t capacity) : capacity_(capacity) {}

  void Hold(uint64_t writer, const T& sample) {
    if (capacity_ == 0) return;
    if (held_.size() == capacity_) held_.pop_front();
    held_.emplace_back(writer, sample);
  }
  // The held samples of `writer`, oldest first; all others are dropped (the
  // pin has a new owner: theirs will not be taken).
  std::vector<T> Release(uint64_t writer) {
    std::vector<T> out;
    for (auto& [w, sample] : held_) {
      if (w == writer) out.push_back(std::move(sample));
    }
    held_.clear();
    return out;
  }
  size_t size() const { return held_.size(); }

 private:
  size_t capacity_;
  std::deque<std::pair<uint64_t, T>> held_;
};

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_SOURCE_PIN_H_
