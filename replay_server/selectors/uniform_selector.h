// UniformSelector: every present slot is equally likely, P = 1 / Size().
// Priorities are validated (CHECK) and otherwise ignored. Every call is O(1)
// (a SlotSet). Threading and error contract: see selector.h.
#ifndef DTD3_REPLAY_SERVER_SELECTORS_UNIFORM_SELECTOR_H_
#define DTD3_REPLAY_SERVER_SELECTORS_UNIFORM_SELECTOR_H_

#include <cstdint>

#include "replay_server/selectors/selector.h"
#include "replay_server/selectors/slot_set.h"

namespace dtd3::replay {

class UniformSelector : public ItemSelector {
 public:
  // capacity in [1, 2^31) (CHECK).
  explicit UniformSelector(int64_t capacity);

  void Insert(int64_t slot, double priority) override;
  void Update(int64_t slot, double priority) override;
  void Delete(int64_t slot) override;
  Selection Sample(Rng& rng) override;
  double Probability(int64_t slot) const override;
  double MaxPriority() const override { return 1.0; }
  double Priority(int64_t slot) const override { return slots_.Contains(slot) ? 1.0 : 0.0; }
  int64_t Size() const override { return slots_.size(); }
  void Clear() override { slots_.Clear(); }
  bool prioritized() const override { return false; }
  double alpha() const override { return 0.0; }

 private:
  SlotSet slots_;
};

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_SELECTORS_UNIFORM_SELECTOR_H_
