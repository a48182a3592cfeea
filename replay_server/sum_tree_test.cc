#include "replay_server/sum_tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace dtd3::replay {
namespace {

// Chi-square statistic of observed counts against expected probabilities.
double ChiSquare(const std::vector<int64_t>& counts, const std::vector<double>& probs, int64_t n) {
  double chi2 = 0.0;
  for (size_t i = 0; i < counts.size(); ++i) {
    const double expected = probs[i] * static_cast<double>(n);
    chi2 += (counts[i] - expected) * (counts[i] - expected) / expected;
  }
  return chi2;
}

TEST(SumTreeTest, TotalMaxAndGetMatchBruteForceUnderRandomUpdates) {
  constexpr int64_t kCapacity = 1000;  // not a power of two: padding leaves
  SumTree tree(kCapacity);
  std::vector<double> leaves(kCapacity, 0.0);
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int64_t> index(0, kCapacity - 1);
  std::uniform_real_distribution<double> value(0.0, 10.0);
  for (int step = 0; step < 20000; ++step) {
    const int64_t i = index(rng);
    const double v = (step % 7 == 0) ? 0.0 : value(rng);  // removals too
    tree.Set(i, v);
    leaves[i] = v;
    if (step % 1000 == 0) {
      long double sum = 0.0L;
      for (double x : leaves) sum += x;
      EXPECT_NEAR(tree.Total(), static_cast<double>(sum), 1e-12 * static_cast<double>(sum));
      EXPECT_EQ(tree.Max(), *std::max_element(leaves.begin(), leaves.end()));
      EXPECT_EQ(tree.Get(tree.ArgMax()), tree.Max());
      EXPECT_EQ(tree.Get(i), v);
    }
  }
}

TEST(SumTreeTest, FindReturnsTheLeafWhoseIntervalHoldsThePrefixSum) {
  SumTree tree(4);
  tree.Set(0, 1.0);
  tree.Set(1, 0.0);
  tree.Set(2, 2.0);
  tree.Set(3, 3.0);
  EXPECT_EQ(tree.Total(), 6.0);
  EXPECT_EQ(tree.Find(0.0), 0);
  EXPECT_EQ(tree.Find(0.999), 0);
  EXPECT_EQ(tree.Find(1.0), 2);  // leaf 1 is empty
  EXPECT_EQ(tree.Find(2.999), 2);
  EXPECT_EQ(tree.Find(3.0), 3);
  EXPECT_EQ(tree.Find(5.999), 3);
  EXPECT_EQ(tree.Find(6.0), 3);    // at the total (rounding): last positive leaf
  EXPECT_EQ(tree.Find(100.0), 3);  // past it
  EXPECT_EQ(tree.Find(-1.0), 0);
}

TEST(SumTreeTest, FindNeverReturnsAZeroLeaf) {
  SumTree tree(5);
  tree.Set(2, 1e-300);
  for (double x : {0.0, 1e-301, 1e-300, 1.0, 1e300}) EXPECT_EQ(tree.Find(x), 2) << x;
  tree.Set(2, 0.0);
  tree.Set(0, 4.0);
  for (double x : {0.0, 3.9, 4.0, 8.0}) EXPECT_EQ(tree.Find(x), 0) << x;
}

TEST(SumTreeTest, ProportionalSamplingFrequenciesPassChiSquare) {
  // P(i) = v_i / sum v. 10 buckets -> 9 degrees of freedom; the 0.999
  // quantile of chi2(9) is 27.88. An off-by-one leaf or a wrong descent gives
  // values in the thousands.
  const std::vector<double> values = {1, 2, 3, 4, 5, 0.5, 7, 8, 9, 10};
  SumTree tree(static_cast<int64_t>(values.size()));
  double total = 0.0;
  for (size_t i = 0; i < values.size(); ++i) {
    tree.Set(static_cast<int64_t>(i), values[i]);
    total += values[i];
  }
  std::vector<double> probs;
  for (double v : values) probs.push_back(v / total);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr int64_t kDraws = 200000;
  std::vector<int64_t> counts(values.size(), 0);
  for (int64_t d = 0; d < kDraws; ++d) ++counts[tree.Find(u(rng) * tree.Total())];
  EXPECT_LT(ChiSquare(counts, probs, kDraws), 27.88);
}

TEST(SumTreeTest, MaxIsCorrectUnderDecreases) {
  SumTree tree(8);
  for (int i = 0; i < 8; ++i) tree.Set(i, i + 1.0);
  EXPECT_EQ(tree.Max(), 8.0);
  EXPECT_EQ(tree.ArgMax(), 7);
  tree.Set(7, 0.5);  // the max decreases: a running max would say 8
  EXPECT_EQ(tree.Max(), 7.0);
  EXPECT_EQ(tree.ArgMax(), 6);
  tree.Set(6, 0.0);
  EXPECT_EQ(tree.Max(), 6.0);
  tree.Set(2, 6.0);  // ties: the leftmost
  EXPECT_EQ(tree.ArgMax(), 2);
  tree.Clear();
  EXPECT_EQ(tree.Max(), 0.0);
  EXPECT_EQ(tree.Total(), 0.0);
}

TEST(SumTreeTest, RoundingDriftStaysBoundedAfterMillionsOfUpdates) {
  // Values over 12 orders of magnitude, and bursts of huge values that are
  // then removed: with Reverb's delta updates the small values would be lost
  // to cancellation (sum += 1e15 ... sum -= 1e15) until a rebuild. Here every
  // ancestor is recomputed from its children, so the relative error of the
  // root stays at the level of one tree of additions (~log2(n) * 1.1e-16).
  constexpr int64_t kCapacity = 1 << 14;
  constexpr int kUpdates = 4000000;
  SumTree tree(kCapacity);
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int64_t> index(0, kCapacity - 1);
  std::uniform_real_distribution<double> log10_value(-6.0, 6.0);
  std::vector<int64_t> huge;
  double worst = 0.0;
  for (int step = 1; step <= kUpdates; ++step) {
    if (step % 100000 == 0) {  // a burst of huge values
      for (int k = 0; k < 16; ++k) {
        huge.push_back(index(rng));
        tree.Set(huge.back(), 1e15);
      }
    } else if (step % 100000 == 50000) {  // removed again
      for (int64_t i : huge) tree.Set(i, std::pow(10.0, log10_value(rng)));
      huge.clear();
      worst = std::max(worst, tree.RelativeDrift());
    } else {
      tree.Set(index(rng), std::pow(10.0, log10_value(rng)));
    }
    if (step % 500000 == 0) worst = std::max(worst, tree.RelativeDrift());
  }
  EXPECT_LT(worst, 1e-12);
  const double before = tree.Total();
  tree.Rebuild();
  EXPECT_EQ(tree.Total(), before);  // Rebuild finds nothing to fix
}

// SetRange must leave exactly the tree that one Set per leaf leaves: every
// node's sum and max, so Total, Max, ArgMax and Find agree bit for bit.
TEST(SumTreeTest, SetRangeGivesTheTreeOfOneSetPerLeaf) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> value(0.0, 3.0);
  for (const int64_t capacity : {1, 5, 64, 1000}) {
    SumTree by_leaf(capacity), by_range(capacity);
    for (int round = 0; round < 200; ++round) {
      const int64_t first = static_cast<int64_t>(rng() % capacity);
      const int64_t n = 1 + static_cast<int64_t>(rng() % std::min<int64_t>(capacity - first, 70));
      std::vector<double> v(static_cast<size_t>(n));
      for (double& x : v) x = round % 7 == 0 ? 0.0 : value(rng);
      for (int64_t i = 0; i < n; ++i) by_leaf.Set(first + i, v[i]);
      by_range.SetRange(first, v.data(), n);
      ASSERT_EQ(by_range.Total(), by_leaf.Total()) << "capacity " << capacity << " round " << round;
      ASSERT_EQ(by_range.Max(), by_leaf.Max());
      ASSERT_EQ(by_range.ArgMax(), by_leaf.ArgMax());
      for (int64_t i = 0; i < capacity; ++i) ASSERT_EQ(by_range.Get(i), by_leaf.Get(i));
      if (by_leaf.Total() > 0) {
        for (int k = 0; k < 20; ++k) {
          const double x = value(rng) / 3.0 * by_leaf.Total();
          ASSERT_EQ(by_range.Find(x), by_leaf.Find(x)) << "prefix sum " << x;
        }
      }
    }
    EXPECT_EQ(by_range.RelativeDrift(), by_leaf.RelativeDrift());
  }
}

TEST(SumTreeDeathTest, RejectsInvalidUse) {
  SumTree tree(4);
  EXPECT_DEATH(tree.Set(0, -1.0), "check failed");
  EXPECT_DEATH(tree.Set(0, std::nan("")), "check failed");
  EXPECT_DEATH(tree.Set(4, 1.0), "check failed");
  EXPECT_DEATH(tree.Find(0.0), "check failed");  // empty tree
  const double values[3] = {1.0, -1.0, 1.0};
  EXPECT_DEATH(tree.SetRange(0, values, 3), "check failed");
  EXPECT_DEATH(tree.SetRange(2, values, 3), "check failed");  // past the last leaf
}

}  // namespace
}  // namespace dtd3::replay
