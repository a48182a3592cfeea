// SlotSet: the set of present slots, dense, with O(1) insert, erase and a
// uniform draw (swap-remove over an array plus its inverse; 8 bytes per slot
// of capacity, no allocation after construction). Used by the uniform
// selector, and by the prioritized one for its all-priorities-zero fallback.
// Not thread-safe; misuse (double insert, erase of an absent slot, draw from
// an empty set) is a CHECK failure.
#ifndef DTD3_REPLAY_SERVER_SELECTORS_SLOT_SET_H_
#define DTD3_REPLAY_SERVER_SELECTORS_SLOT_SET_H_

#include <cstdint>
#include <vector>

#include "replay_server/selectors/selector.h"

namespace dtd3::replay {

class SlotSet {
 public:
  // capacity in [1, 2^31) (CHECK).
  explicit SlotSet(int64_t capacity);
  void Insert(int64_t slot);  // CHECKs absent
  void Erase(int64_t slot);   // CHECKs present
  bool Contains(int64_t slot) const;
  int64_t Draw(Rng& rng) const;  // CHECKs non-empty
  int64_t size() const { return static_cast<int64_t>(slots_.size()); }
  void Clear();

 private:
  std::vector<int32_t> slots_;     // present slots, unordered
  std::vector<int32_t> position_;  // slot -> index in slots_, or -1
};

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_SELECTORS_SLOT_SET_H_
