#include "replay_server/selectors/prioritized_selector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace dtd3::replay {
namespace {

// Draws `draws` samples and returns the chi-square statistic against
// `probs` (slot -> expected probability; slots with probability 0 must never
// be drawn, which is checked).
double ChiSquareOfDraws(PrioritizedSelector& selector, const std::vector<double>& probs, int64_t draws, Rng& rng) {
  std::vector<int64_t> counts(probs.size(), 0);
  for (int64_t d = 0; d < draws; ++d) {
    const ItemSelector::Selection s = selector.Sample(rng);
    EXPECT_NEAR(s.probability, probs[s.slot], 1e-12);
    ++counts[s.slot];
  }
  double chi2 = 0.0;
  for (size_t i = 0; i < probs.size(); ++i) {
    if (probs[i] == 0.0) {
      EXPECT_EQ(counts[i], 0) << "slot " << i;
      continue;
    }
    const double expected = probs[i] * static_cast<double>(draws);
    chi2 += (counts[i] - expected) * (counts[i] - expected) / expected;
  }
  return chi2;
}

std::vector<double> PowerProbabilities(const std::vector<double>& priorities, double alpha) {
  std::vector<double> probs;
  double total = 0.0;
  for (double p : priorities) total += p == 0.0 ? 0.0 : std::pow(p, alpha);
  for (double p : priorities) probs.push_back(p == 0.0 ? 0.0 : std::pow(p, alpha) / total);
  return probs;
}

// A run put at once is the selector that one Insert (then Update) per slot
// makes: the same priorities, probabilities, size and max, and the same draws.
TEST(PrioritizedSelectorTest, APutRunEqualsOneCallPerSlot) {
  PrioritizedSelector by_slot(16, 0.6), by_run(16, 0.6);
  const std::vector<double> first = {0.5, 2.0, 0.0, 7.0, 1.0};
  for (int i = 0; i < 5; ++i) by_slot.Insert(3 + i, first[i]);
  by_run.PutRun(3, 5, first.data(), 0.0, false);
  for (int i = 8; i < 12; ++i) by_slot.Insert(i, 4.5);  // no priorities: the fill value
  by_run.PutRun(8, 4, nullptr, 4.5, false);
  const std::vector<double> again = {3.0, 0.25};
  for (int i = 0; i < 2; ++i) by_slot.Update(4 + i, again[i]);
  by_run.PutRun(4, 2, again.data(), 0.0, true);
  EXPECT_EQ(by_run.Size(), by_slot.Size());
  EXPECT_EQ(by_run.MaxPriority(), by_slot.MaxPriority());
  for (int slot = 0; slot < 16; ++slot) {
    EXPECT_EQ(by_run.Priority(slot), by_slot.Priority(slot)) << "slot " << slot;
    EXPECT_EQ(by_run.Probability(slot), by_slot.Probability(slot)) << "slot " << slot;
  }
  Rng a(5), b(5);
  for (int d = 0; d < 100; ++d) EXPECT_EQ(by_run.Sample(a).slot, by_slot.Sample(b).slot);
}

TEST(PrioritizedSelectorDeathTest, APutRunOverAbsentSlotsAsPresentIsABug) {
  PrioritizedSelector selector(8, 0.6);
  EXPECT_DEATH(selector.PutRun(0, 2, nullptr, 1.0, true), "absent slot");
}

TEST(PrioritizedSelectorTest, FrequenciesMatchPowerOfPriorities) {
  // P(i) = p_i^0.6 / sum p^0.6 over 10 slots (9 dof; chi2 0.999 quantile
  // 27.88). Sampling by p instead of p^alpha gives a chi-square in the
  // thousands.
  const std::vector<double> priorities = {0.1, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 3.0, 0.01, 1.5};
  PrioritizedSelector selector(10, 0.6);
  for (int i = 0; i < 10; ++i) selector.Insert(i, priorities[i]);
  Rng rng(31);
  EXPECT_LT(ChiSquareOfDraws(selector, PowerProbabilities(priorities, 0.6), 300000, rng), 27.88);
}

TEST(PrioritizedSelectorTest, UpdatesAndDeletesChangeTheDistribution) {
  std::vector<double> priorities = {1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  PrioritizedSelector selector(8, 1.0);
  for (int i = 0; i < 8; ++i) selector.Insert(i, priorities[i]);
  selector.Update(3, 10.0);
  priorities[3] = 10.0;
  selector.Delete(5);
  priorities[5] = 0.0;
  selector.Update(0, 0.0);  // zero priority: never drawn
  priorities[0] = 0.0;
  const std::vector<double> probs = PowerProbabilities(priorities, 1.0);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(selector.Probability(i), probs[i], 1e-15) << i;
  Rng rng(32);
  EXPECT_LT(ChiSquareOfDraws(selector, probs, 200000, rng), 20.52);  // 5 dof (6 positive slots)
  EXPECT_NEAR(selector.tree().Total(), 15.0, 1e-12);                 // brute force: 5 * 1 + 10
}

TEST(PrioritizedSelectorTest, MaxPriorityFollowsPresentItems) {
  PrioritizedSelector selector(4, 0.6);
  EXPECT_EQ(selector.MaxPriority(), 1.0);  // empty
  selector.Insert(0, 2.0);
  selector.Insert(1, 7.5);
  selector.Insert(2, 3.0);
  EXPECT_EQ(selector.MaxPriority(), 7.5);  // raw, not 7.5^alpha
  selector.Update(1, 0.5);
  EXPECT_EQ(selector.MaxPriority(), 3.0);
  selector.Delete(2);
  EXPECT_EQ(selector.MaxPriority(), 2.0);
}

TEST(PrioritizedSelectorTest, AllZeroPrioritiesFallBackToUniform) {
  PrioritizedSelector selector(6, 0.6);
  for (int i : {1, 3, 4}) selector.Insert(i, 0.0);
  EXPECT_EQ(selector.MaxPriority(), 0.0);
  EXPECT_DOUBLE_EQ(selector.Probability(3), 1.0 / 3);
  Rng rng(33);
  const std::vector<double> probs = {0, 1.0 / 3, 0, 1.0 / 3, 1.0 / 3, 0};
  EXPECT_LT(ChiSquareOfDraws(selector, probs, 60000, rng), 13.82);  // 2 dof
}

TEST(PrioritizedSelectorTest, AlphaZeroIsUniformOverPositivePriorities) {
  PrioritizedSelector selector(4, 0.0);
  selector.Insert(0, 100.0);
  selector.Insert(1, 0.001);
  selector.Insert(2, 0.0);  // 0^0 taken as 0: still never drawn
  EXPECT_DOUBLE_EQ(selector.Probability(0), 0.5);
  EXPECT_DOUBLE_EQ(selector.Probability(1), 0.5);
  EXPECT_EQ(selector.Probability(2), 0.0);
}

TEST(PrioritizedSelectorDeathTest, RejectsMisuse) {
  PrioritizedSelector selector(4, 0.6);
  selector.Insert(0, 1.0);
  EXPECT_DEATH(selector.Insert(0, 1.0), "already present");
  EXPECT_DEATH(selector.Update(1, 1.0), "absent");
  EXPECT_DEATH(selector.Insert(1, std::nan("")), "priority");
  EXPECT_DEATH(PrioritizedSelector(4, -1.0), "alpha");
}

}  // namespace
}  // namespace dtd3::replay
