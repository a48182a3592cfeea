// SumTree: a complete binary tree over a fixed number of non-negative double
// values ("leaves"), keeping for every node the sum and the max of its
// subtree. It answers "which leaf holds prefix sum x" for proportional
// sampling, and "which leaf is largest" for giving new items the current max
// priority (correct under decreases and removals, unlike a running max).
//
// Rounding: Reverb adds the change of a leaf to every ancestor and rebuilds
// the tree once the drift |node - (left + right)| passes 1e-4. We apply the
// same guard in its strictest form: every Set() recomputes each ancestor on
// the path from its two children (same O(log n) memory traffic, because the
// max needs the sibling anyway), so the drift threshold is 0 on every touched
// node. Each node is then exactly fl(left + right) of its current children and
// error cannot accumulate with the number of updates: |Total() - exact sum|
// stays below ~log2(n) * 2^-53 * Total() forever (tested over millions of
// updates). Rebuild() recomputes everything from the leaves and
// RelativeDrift() measures the error against an exact sum, for tests and
// health checks.
//
// Threading: not thread-safe; the owner (a selector inside the table)
// serialises calls. No call allocates after construction.
#ifndef DTD3_REPLAY_SERVER_SUM_TREE_H_
#define DTD3_REPLAY_SERVER_SUM_TREE_H_

#include <cstdint>
#include <vector>

namespace dtd3::replay {

class SumTree {
 public:
  // All leaves start at 0. capacity must be > 0 (CHECK). Memory: 32 bytes
  // per leaf rounded up to a power of two (32 MiB for 1e6 leaves).
  explicit SumTree(int64_t capacity);

  int64_t capacity() const { return capacity_; }

  // Sets leaf `index` (0 <= index < capacity) to `value` (finite, >= 0);
  // violations are CHECK failures. O(log n).
  void Set(int64_t index, double value);

  // Sets leaves [first, first + n) to values[0, n) (each finite, >= 0;
  // first + n <= capacity): the same tree as n calls of Set, bit for bit,
  // with each touched inner node recomputed once, level by level.
  // O(n + log capacity).
  void SetRange(int64_t first, const double* values, int64_t n);
  // Value of leaf `index`. O(1).
  double Get(int64_t index) const;

  // Sum of all leaves. O(1).
  double Total() const { return sum_[1]; }

  // Largest leaf value (0 when all are 0). O(1).
  double Max() const { return max_[1]; }

  // Index of a leaf holding Max() (the leftmost one). O(log n).
  int64_t ArgMax() const;

  // The leaf i whose interval [sum(leaves < i), sum(leaves <= i)) holds
  // `prefix_sum`. Requires Total() > 0 (CHECK). Always returns a leaf with a
  // value > 0: a prefix_sum at or past Total() (e.g. by rounding) gives the
  // last positive leaf, a negative one the first. O(log n).
  int64_t Find(double prefix_sum) const;

  // Sets every leaf to 0. O(n).
  void Clear();

  // Recomputes every inner node from the leaves. O(n).
  void Rebuild();

  // |Total() - exact sum of the leaves| / exact sum (0 when both are 0), the
  // exact sum taken in long double. O(n); for tests and health checks.
  double RelativeDrift() const;

 private:
  void Recompute(int64_t node);

  int64_t capacity_;
  int64_t leaves_;           // power of two >= capacity_; leaf i is node leaves_ + i
  std::vector<double> sum_;  // node -> sum of subtree; node 1 is the root
  std::vector<double> max_;  // node -> max leaf in subtree
};

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_SUM_TREE_H_
