#include "replay_server/selectors/uniform_selector.h"

#include <cmath>

#include "common/util/check.h"

namespace dtd3::replay {

namespace {
void CheckPriority(double priority) {
  DTD3_CHECK(std::isfinite(priority) && priority >= 0.0) << "priority " << priority;
}
}  // namespace

UniformSelector::UniformSelector(int64_t capacity) : slots_(capacity) {}

void UniformSelector::Insert(int64_t slot, double priority) {
  CheckPriority(priority);
  slots_.Insert(slot);
}

void UniformSelector::Update(int64_t slot, double priority) {
  CheckPriority(priority);
  DTD3_CHECK(slots_.Contains(slot)) << "update of absent slot " << slot;
}

void UniformSelector::Delete(int64_t slot) { slots_.Erase(slot); }

ItemSelector::Selection UniformSelector::Sample(Rng& rng) {
  const int64_t slot = slots_.Draw(rng);
  return {slot, 1.0 / static_cast<double>(slots_.size())};
}

double UniformSelector::Probability(int64_t slot) const {
  return slots_.Contains(slot) ? 1.0 / static_cast<double>(slots_.size()) : 0.0;
}

}  // namespace dtd3::replay
