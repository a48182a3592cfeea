#include "replay_server/sum_tree.h"

#include <algorithm>
#include <cmath>

#include "common/util/check.h"

namespace dtd3::replay {

SumTree::SumTree(int64_t capacity) : capacity_(capacity), leaves_(1) {
  DTD3_CHECK(capacity > 0) << "capacity " << capacity;
  while (leaves_ < capacity_) leaves_ *= 2;
  sum_.assign(2 * leaves_, 0.0);
  max_.assign(2 * leaves_, 0.0);
}

void SumTree::Recompute(int64_t node) {
  const double l_sum = sum_[2 * node];
  const double r_sum = sum_[2 * node + 1];
  sum_[node] = l_sum + r_sum;
  max_[node] = std::max(max_[2 * node], max_[2 * node + 1]);
}

void SumTree::Set(int64_t index, double value) {
  DTD3_CHECK(index >= 0 && index < capacity_) << "index " << index << " capacity " << capacity_;
  DTD3_CHECK(std::isfinite(value) && value >= 0.0) << "value " << value;
  int64_t node = leaves_ + index;
  sum_[node] = value;
  max_[node] = value;
  for (node /= 2; node >= 1; node /= 2) Recompute(node);
}

void SumTree::SetRange(int64_t first, const double* values, int64_t n) {
  DTD3_CHECK(first >= 0 && n >= 0 && first + n <= capacity_)
      << "range [" << first << ", " << first + n << ") capacity " << capacity_;
  if (n == 0) return;
  for (int64_t i = 0; i < n; ++i) {
    DTD3_CHECK(std::isfinite(values[i]) && values[i] >= 0.0) << "value " << values[i];
    sum_[leaves_ + first + i] = values[i];
    max_[leaves_ + first + i] = values[i];
  }
  // Each level's touched nodes are the parents of the level below's.
  for (int64_t lo = (leaves_ + first) / 2, hi = (leaves_ + first + n - 1) / 2; lo >= 1; lo /= 2, hi /= 2) {
    for (int64_t node = lo; node <= hi; ++node) Recompute(node);
  }
}

double SumTree::Get(int64_t index) const {
  DTD3_CHECK(index >= 0 && index < capacity_) << "index " << index << " capacity " << capacity_;
  return sum_[leaves_ + index];
}

int64_t SumTree::ArgMax() const {
  int64_t node = 1;
  while (node < leaves_) {
    // max_ is an exact copy of one leaf, so equality is exact.
    node = (max_[2 * node] == max_[node]) ? 2 * node : 2 * node + 1;
  }
  return node - leaves_;
}

int64_t SumTree::Find(double prefix_sum) const {
  DTD3_CHECK(sum_[1] > 0.0) << "Find on a tree with total " << sum_[1];
  // Invariant: sum_[node] > 0, so at least one child has a positive sum and
  // we never descend into an empty subtree (padding leaves, rounding).
  int64_t node = 1;
  double x = prefix_sum;
  while (node < leaves_) {
    const int64_t left = 2 * node;
    const double l_sum = sum_[left];
    if (sum_[left + 1] <= 0.0 || (x < l_sum && l_sum > 0.0)) {
      node = left;
    } else {
      x -= l_sum;
      node = left + 1;
    }
  }
  return node - leaves_;
}

void SumTree::Clear() {
  std::fill(sum_.begin(), sum_.end(), 0.0);
  std::fill(max_.begin(), max_.end(), 0.0);
}

void SumTree::Rebuild() {
  for (int64_t node = leaves_ - 1; node >= 1; --node) Recompute(node);
}

double SumTree::RelativeDrift() const {
  long double exact = 0.0L;
  for (int64_t i = 0; i < capacity_; ++i) exact += sum_[leaves_ + i];
  if (exact == 0.0L) return sum_[1] == 0.0 ? 0.0 : INFINITY;
  return static_cast<double>(std::fabs(static_cast<long double>(sum_[1]) - exact) / exact);
}

}  // namespace dtd3::replay
