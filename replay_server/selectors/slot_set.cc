#include "replay_server/selectors/slot_set.h"

#include <limits>

#include "common/util/check.h"

namespace dtd3::replay {

SlotSet::SlotSet(int64_t capacity) {
  DTD3_CHECK(capacity > 0 && capacity <= std::numeric_limits<int32_t>::max()) << "capacity " << capacity;
  slots_.reserve(capacity);
  position_.assign(capacity, -1);
}

bool SlotSet::Contains(int64_t slot) const {
  return slot >= 0 && slot < static_cast<int64_t>(position_.size()) && position_[slot] >= 0;
}

void SlotSet::Insert(int64_t slot) {
  DTD3_CHECK(slot >= 0 && slot < static_cast<int64_t>(position_.size())) << "slot " << slot;
  DTD3_CHECK(position_[slot] < 0) << "slot " << slot << " already present";
  position_[slot] = static_cast<int32_t>(slots_.size());
  slots_.push_back(static_cast<int32_t>(slot));  // never reallocates: reserved
}

void SlotSet::Erase(int64_t slot) {
  DTD3_CHECK(Contains(slot)) << "slot " << slot << " absent";
  const int32_t pos = position_[slot];
  const int32_t last = slots_.back();
  slots_[pos] = last;
  position_[last] = pos;
  slots_.pop_back();
  position_[slot] = -1;
}

int64_t SlotSet::Draw(Rng& rng) const {
  DTD3_CHECK(!slots_.empty()) << "draw from an empty set";
  return slots_[UniformIndex(rng, static_cast<int64_t>(slots_.size()))];
}

void SlotSet::Clear() {
  for (int32_t slot : slots_) position_[slot] = -1;
  slots_.clear();
}

}  // namespace dtd3::replay
