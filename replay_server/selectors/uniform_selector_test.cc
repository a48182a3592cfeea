#include "replay_server/selectors/uniform_selector.h"

#include <gtest/gtest.h>

#include <vector>

namespace dtd3::replay {
namespace {

TEST(UniformSelectorTest, FrequenciesAreUniformOverPresentSlots) {
  // 8 present slots out of 16 -> 7 degrees of freedom; 0.999 quantile of
  // chi2(7) is 24.32. Absent slots must never be drawn.
  UniformSelector selector(16);
  for (int slot = 0; slot < 16; ++slot) selector.Insert(slot, slot + 1.0);  // priorities ignored
  for (int slot = 1; slot < 16; slot += 2) selector.Delete(slot);
  ASSERT_EQ(selector.Size(), 8);
  Rng rng(21);
  constexpr int kDraws = 160000;
  std::vector<int64_t> counts(16, 0);
  for (int d = 0; d < kDraws; ++d) {
    const ItemSelector::Selection s = selector.Sample(rng);
    ASSERT_DOUBLE_EQ(s.probability, 1.0 / 8);
    ++counts[s.slot];
  }
  double chi2 = 0.0;
  const double expected = kDraws / 8.0;
  for (int slot = 0; slot < 16; ++slot) {
    if (slot % 2 == 1) {
      EXPECT_EQ(counts[slot], 0) << slot;
    } else {
      chi2 += (counts[slot] - expected) * (counts[slot] - expected) / expected;
    }
  }
  EXPECT_LT(chi2, 24.32);
}

TEST(UniformSelectorTest, InsertDeleteKeepSizeAndProbability) {
  UniformSelector selector(4);
  EXPECT_EQ(selector.Size(), 0);
  EXPECT_EQ(selector.MaxPriority(), 1.0);
  selector.Insert(2, 0.0);
  selector.Insert(0, 5.0);
  EXPECT_EQ(selector.Size(), 2);
  EXPECT_DOUBLE_EQ(selector.Probability(2), 0.5);
  EXPECT_EQ(selector.Probability(1), 0.0);
  selector.Update(2, 3.0);
  selector.Delete(2);
  EXPECT_EQ(selector.Size(), 1);
  Rng rng(1);
  EXPECT_EQ(selector.Sample(rng).slot, 0);
  selector.Clear();
  EXPECT_EQ(selector.Size(), 0);
  selector.Insert(2, 1.0);  // a cleared slot can be inserted again
  EXPECT_EQ(selector.Size(), 1);
}

TEST(UniformSelectorDeathTest, RejectsMisuse) {
  UniformSelector selector(4);
  selector.Insert(1, 1.0);
  Rng rng(1);
  EXPECT_DEATH(selector.Insert(1, 1.0), "already present");
  EXPECT_DEATH(selector.Delete(2), "absent");
  EXPECT_DEATH(selector.Update(3, 1.0), "absent");
  EXPECT_DEATH(selector.Insert(2, -1.0), "priority");
  UniformSelector empty(4);
  EXPECT_DEATH(empty.Sample(rng), "empty");
}

}  // namespace
}  // namespace dtd3::replay
