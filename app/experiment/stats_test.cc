#include "app/experiment/stats.h"

#include <gtest/gtest.h>

namespace dtd3::app::experiment {
namespace {

// Hand-computed: 170 of 200, p = 0.85, z = 1.96:
// centre = (0.85 + 3.8416/400) / (1 + 3.8416/200) = 0.859604 / 1.019208 = 0.843404,
// half = 1.96 sqrt(0.1275/200 + 3.8416/160000) / 1.019208 = 0.049461: [0.793943, 0.892865].
TEST(StatsTest, WilsonIntervalMatchesTheHandComputedBounds) {
  const Interval i = WilsonInterval(170, 200);
  EXPECT_NEAR(i.low, 0.793943, 1e-5);
  EXPECT_NEAR(i.high, 0.892865, 1e-5);
}

TEST(StatsTest, WilsonIntervalStaysInsideZeroOneAtTheEnds) {
  const Interval all = WilsonInterval(200, 200), none = WilsonInterval(0, 200);
  EXPECT_DOUBLE_EQ(all.high, 1.0);
  EXPECT_GT(all.low, 0.98);
  EXPECT_DOUBLE_EQ(none.low, 0.0);
  EXPECT_LT(none.high, 0.02);
  const Interval empty = WilsonInterval(0, 0);
  EXPECT_DOUBLE_EQ(empty.low, 0.0);
  EXPECT_DOUBLE_EQ(empty.high, 1.0);
}

// 0.815, 0.835, 0.850: mean 0.833333, deviations -0.018333, 0.001667,
// 0.016667, squares sum 0.00061667, / 2 = 0.00030833, sqrt 0.017559.
TEST(StatsTest, MeanAndSpreadMatchHandComputedValues) {
  const Spread s = MeanAndSpread({0.815, 0.835, 0.850});
  EXPECT_EQ(s.n, 3);
  EXPECT_NEAR(s.mean, 0.833333, 1e-6);
  EXPECT_NEAR(s.stddev, 0.017559, 1e-6);
  EXPECT_DOUBLE_EQ(s.min, 0.815);
  EXPECT_DOUBLE_EQ(s.max, 0.850);
  const Spread one = MeanAndSpread({0.5});
  EXPECT_EQ(one.n, 1);
  EXPECT_DOUBLE_EQ(one.stddev, 0.0);
  EXPECT_EQ(MeanAndSpread({}).n, 0);
}

}  // namespace
}  // namespace dtd3::app::experiment
