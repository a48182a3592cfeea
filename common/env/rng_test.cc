#include "common/env/rng.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dtd3::env {
namespace {

TEST(RngTest, SameSeedSameSequenceDifferentSeedDifferent) {
  Rng a(17), b(17), c(18);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    differs = differs || x != c.NextU64();
  }
  EXPECT_TRUE(differs);
}

TEST(RngTest, KnownFirstOutputs) {
  // Pins the generator across compilers and standard libraries: a change
  // here changes every seeded episode.
  Rng rng(0);
  EXPECT_EQ(rng.NextU64(), 11091344671253066420ULL);
  EXPECT_DOUBLE_EQ(rng.Normal(), 0.91803498155729635);
}

TEST(RngTest, UniformRangeAndMean) {
  Rng rng(1);
  double sum = 0.0;
  const int n = 1000000;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const double o = rng.UniformOpen();
    ASSERT_GT(o, 0.0);
    ASSERT_LT(o, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / n, 0.5, 0.002);  // std error 2.9e-4
}

TEST(RngTest, NormalMomentsAndTails) {
  Rng rng(2);
  const int n = 2000000;
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  int within1 = 0, beyond_tail = 0, beyond2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.Normal();
    s1 += x;
    s2 += x * x;
    s3 += x * x * x;
    s4 += x * x * x * x;
    within1 += std::fabs(x) < 1.0;
    beyond2 += std::fabs(x) > 2.0;
    beyond_tail += std::fabs(x) > 3.442619855899;  // the ziggurat's tail
  }
  EXPECT_NEAR(s1 / n, 0.0, 0.003);
  EXPECT_NEAR(s2 / n, 1.0, 0.005);
  EXPECT_NEAR(s3 / n, 0.0, 0.01);
  EXPECT_NEAR(s4 / n, 3.0, 0.03);
  EXPECT_NEAR(static_cast<double>(within1) / n, 0.682689, 0.0015);
  EXPECT_NEAR(static_cast<double>(beyond2) / n, 0.0455003, 0.0008);
  EXPECT_NEAR(static_cast<double>(beyond_tail) / n, 5.7609e-4, 0.0001);
}

TEST(RngTest, ExponentialMean) {
  Rng rng(3);
  double sum = 0.0;
  const int n = 400000;
  for (int i = 0; i < n; ++i) sum += rng.Exponential(5.0);
  EXPECT_NEAR(sum / n, 5.0, 0.05);  // std error 0.008
}

}  // namespace
}  // namespace dtd3::env
