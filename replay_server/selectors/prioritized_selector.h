// PrioritizedSelector: proportional prioritized replay (Schaul et al. 2016),
// P(i) = p_i^alpha / sum_k p_k^alpha, over a SumTree of p^alpha.
//
// - A priority of 0 gives probability 0 even when alpha = 0 (0^0 taken as 0,
//   as in Reverb). If every present priority is 0, Sample() falls back to
//   uniform over the present slots, P = 1 / Size().
// - MaxPriority() is the largest raw priority among present items, exact
//   under decreases and deletions (the tree's max, mapped back to the raw
//   value). With alpha = 0 all positive priorities weigh the same, so it
//   returns some positive priority, not necessarily the largest; sampling is
//   uniform then and the difference has no effect.
// - Costs: Insert/Update/Delete/Sample/MaxPriority O(log n), Probability O(1).
//   Memory about 50 bytes per slot of capacity (48 MiB for 1e6).
// Threading and error contract: see selector.h.
#ifndef DTD3_REPLAY_SERVER_SELECTORS_PRIORITIZED_SELECTOR_H_
#define DTD3_REPLAY_SERVER_SELECTORS_PRIORITIZED_SELECTOR_H_

#include <cstdint>
#include <vector>

#include "replay_server/selectors/selector.h"
#include "replay_server/selectors/slot_set.h"
#include "replay_server/sum_tree.h"

namespace dtd3::replay {

class PrioritizedSelector : public ItemSelector {
 public:
  // capacity in [1, 2^31), alpha finite and >= 0 (CHECK; the config is
  // validated before, see replay_config.h).
  PrioritizedSelector(int64_t capacity, double alpha);

  void Insert(int64_t slot, double priority) override;
  void Update(int64_t slot, double priority) override;
  // One tree pass for the whole run (SumTree::SetRange).
  void PutRun(int64_t first, int64_t n, const double* priorities, double fill, bool present) override;
  void Delete(int64_t slot) override;
  Selection Sample(Rng& rng) override;
  double Probability(int64_t slot) const override;
  double MaxPriority() const override;
  double Priority(int64_t slot) const override { return present_.Contains(slot) ? priority_[slot] : 0.0; }
  int64_t Size() const override { return present_.size(); }
  void Clear() override;

  bool prioritized() const override { return true; }
  double alpha() const override { return alpha_; }
  // The underlying tree of p^alpha (for tests and health checks).
  const SumTree& tree() const { return tree_; }

 private:
  double Weight(double priority) const;

  double alpha_;
  SumTree tree_;                  // slot -> p^alpha
  std::vector<double> priority_;  // slot -> raw p (0 when absent)
  SlotSet present_;
  std::vector<double> run_weights_;  // PutRun's p^alpha; grows to the largest run once
};

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_SELECTORS_PRIORITIZED_SELECTOR_H_
