#include "replay_server/selectors/prioritized_selector.h"

#include <algorithm>
#include <cmath>

#include "common/util/check.h"

namespace dtd3::replay {

PrioritizedSelector::PrioritizedSelector(int64_t capacity, double alpha)
    : alpha_(alpha), tree_(capacity), priority_(capacity, 0.0), present_(capacity) {
  DTD3_CHECK(std::isfinite(alpha) && alpha >= 0.0) << "alpha " << alpha;
}

double PrioritizedSelector::Weight(double priority) const {
  DTD3_CHECK(std::isfinite(priority) && priority >= 0.0) << "priority " << priority;
  if (priority == 0.0) return 0.0;
  if (alpha_ == 1.0) return priority;
  const double w = std::pow(priority, alpha_);
  // p^alpha overflows only for absurd priorities (p > 1e308^(1/alpha)).
  DTD3_CHECK(std::isfinite(w)) << "priority " << priority << " ^ alpha " << alpha_ << " overflows";
  return w;
}

void PrioritizedSelector::Insert(int64_t slot, double priority) {
  const double w = Weight(priority);
  present_.Insert(slot);
  priority_[slot] = priority;
  tree_.Set(slot, w);
}

void PrioritizedSelector::Update(int64_t slot, double priority) {
  const double w = Weight(priority);
  DTD3_CHECK(present_.Contains(slot)) << "update of absent slot " << slot;
  priority_[slot] = priority;
  tree_.Set(slot, w);
}

void PrioritizedSelector::PutRun(int64_t first, int64_t n, const double* priorities, double fill, bool present) {
  if (n <= 0) return;
  if (static_cast<int64_t>(run_weights_.size()) < n) run_weights_.resize(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    const int64_t slot = first + i;
    const double p = priorities != nullptr ? priorities[i] : fill;
    run_weights_[i] = Weight(p);
    if (present) {
      DTD3_CHECK(present_.Contains(slot)) << "update of absent slot " << slot;
    } else {
      present_.Insert(slot);
    }
    priority_[slot] = p;
  }
  tree_.SetRange(first, run_weights_.data(), n);
}

void PrioritizedSelector::Delete(int64_t slot) {
  present_.Erase(slot);
  priority_[slot] = 0.0;
  tree_.Set(slot, 0.0);
}

ItemSelector::Selection PrioritizedSelector::Sample(Rng& rng) {
  DTD3_CHECK(Size() > 0) << "sample from an empty selector";
  const double total = tree_.Total();
  if (total <= 0.0) {
    return {present_.Draw(rng), 1.0 / static_cast<double>(Size())};
  }
  const int64_t slot = tree_.Find(UniformDouble(rng) * total);
  // Absent slots have weight 0 and Find never returns a zero leaf.
  DTD3_CHECK(present_.Contains(slot)) << "sum tree returned absent slot " << slot;
  return {slot, tree_.Get(slot) / total};
}

double PrioritizedSelector::Probability(int64_t slot) const {
  if (!present_.Contains(slot)) return 0.0;
  const double total = tree_.Total();
  if (total <= 0.0) return 1.0 / static_cast<double>(Size());
  return tree_.Get(slot) / total;
}

double PrioritizedSelector::MaxPriority() const {
  if (Size() == 0) return 1.0;
  return priority_[tree_.ArgMax()];
}

void PrioritizedSelector::Clear() {
  tree_.Clear();
  std::fill(priority_.begin(), priority_.end(), 0.0);
  present_.Clear();
}

}  // namespace dtd3::replay
