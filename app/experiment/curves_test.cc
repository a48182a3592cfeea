#include "app/experiment/curves.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dtd3::app::experiment {
namespace {

// Three seeds stepping at different env steps: at each grid point the mean,
// min and max of each seed's last value so far; the grid ends at the
// shortest seed.
TEST(ExperimentCurvesTest, CombineTakesEachSeedsLastValueAndTheBandOverSeeds) {
  const std::vector<SeedCurve> seeds = {{{100, 200, 300, 400}, {0.1, 0.2, 0.3, 0.4}},
                                        {{150, 250, 350}, {0.5, 0.6, 0.7}},
                                        {{100, 300, 500}, {0.0, 0.9, 1.0}}};
  const BandCurve b = Combine(seeds, 8);  // x = 0, 50, ..., 350
  ASSERT_EQ(b.seeds, 3);
  ASSERT_EQ(b.x.size(), 8u);
  EXPECT_DOUBLE_EQ(b.x.back(), 350);
  EXPECT_TRUE(std::isnan(b.mean[0])) << "no seed has a value at 0";
  EXPECT_TRUE(std::isnan(b.mean[2])) << "seed 2 starts at 150";
  // x = 150: 0.1, 0.5, 0.0.
  EXPECT_DOUBLE_EQ(b.x[3], 150);
  EXPECT_NEAR(b.mean[3], 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(b.low[3], 0.0);
  EXPECT_DOUBLE_EQ(b.high[3], 0.5);
  // x = 350: 0.3, 0.7, 0.9.
  EXPECT_NEAR(b.mean[7], (0.3 + 0.7 + 0.9) / 3, 1e-12);
  EXPECT_DOUBLE_EQ(b.low[7], 0.3);
  EXPECT_DOUBLE_EQ(b.high[7], 0.9);
  EXPECT_EQ(Combine({}).seeds, 0);
  EXPECT_TRUE(Combine({}).x.empty());
}

}  // namespace
}  // namespace dtd3::app::experiment
