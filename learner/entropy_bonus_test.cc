#include "learner/entropy_bonus.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace dtd3::learner {
namespace {

std::vector<float> GaussianStates(int n, int d, uint32_t seed, float scale = 1.0f) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, scale);
  std::vector<float> s(static_cast<size_t>(n) * d);
  for (float& x : s) x = normal(rng);
  return s;
}

TEST(EntropyBonusTest, AnIsolatedStateEarnsTheLargestBonus) {
  const int n = 32, d = 6;
  std::vector<float> s = GaussianStates(n, d, 1, 0.1f);  // a tight cluster ...
  for (int c = 0; c < d; ++c) s[5 * d + c] = 5.0f;      // ... and one state far away
  EntropyBonus bonus(d, 16, 3, 7);
  std::vector<float> b(n);
  bonus.Compute(s.data(), n, /*update_statistics=*/false, b.data());
  EXPECT_EQ(std::max_element(b.begin(), b.end()) - b.begin(), 5);
  for (int i = 0; i < n; ++i) {
    if (i == 5) continue;
    EXPECT_LT(b[i], 0.3f * b[5]) << i;
  }
}

TEST(EntropyBonusTest, BonusIsLogOfOnePlusTheKthNeighbourDistanceWhichScalesWithTheStates) {
  // The embedding is linear, so doubling every state doubles every distance:
  // exp(b) - 1 doubles exactly (up to float rounding) while the std is 1.
  const int n = 20, d = 4;
  const std::vector<float> s = GaussianStates(n, d, 2);
  std::vector<float> s2(s);
  for (float& x : s2) x *= 2.0f;
  EntropyBonus bonus(d, 8, 2, 3);
  std::vector<float> b(n), b2(n);
  bonus.Compute(s.data(), n, false, b.data());
  bonus.Compute(s2.data(), n, false, b2.data());
  for (int i = 0; i < n; ++i) {
    EXPECT_GT(b[i], 0.0f) << i;
    EXPECT_NEAR(std::expm1(b2[i]), 2.0 * std::expm1(b[i]), 1e-4 * std::expm1(b2[i])) << i;
  }
}

TEST(EntropyBonusTest, DuplicatesWithinKGiveZero) {
  // Every state appears three times: its 2nd nearest other item is a copy.
  const int d = 3;
  std::vector<float> s;
  for (int u = 0; u < 5; ++u) {
    const std::vector<float> one = GaussianStates(1, d, 10 + u);
    for (int r = 0; r < 3; ++r) s.insert(s.end(), one.begin(), one.end());
  }
  EntropyBonus bonus(d, 8, 2, 3);
  std::vector<float> b(15);
  bonus.Compute(s.data(), 15, false, b.data());
  for (float x : b) EXPECT_EQ(x, 0.0f);
}

TEST(EntropyBonusTest, RunningStdNormalisesTheBonusToUnitSpread) {
  const int n = 64, d = 5;
  EntropyBonus bonus(d, 32, 3, 1);
  std::vector<float> b(n);
  std::vector<double> all;
  for (int it = 0; it < 50; ++it) {
    const std::vector<float> s = GaussianStates(n, d, 100 + it, 3.0f);
    bonus.Compute(s.data(), n, /*update_statistics=*/true, b.data());
    if (it >= 10) all.insert(all.end(), b.begin(), b.end());
  }
  double mean = 0, var = 0;
  for (double x : all) mean += x;
  mean /= all.size();
  for (double x : all) var += (x - mean) * (x - mean);
  var /= all.size() - 1;
  EXPECT_NEAR(std::sqrt(var), 1.0, 0.1);
  EXPECT_GT(bonus.running_std(), 0.0);

  // The state round-trips (into a differently seeded one); without updates
  // the output is then reproducible.
  EntropyBonus restored(d, 32, 3, 2);
  ASSERT_TRUE(restored.SetState(bonus.State()).ok());
  const std::vector<float> probe = GaussianStates(n, d, 999, 3.0f);
  std::vector<float> x(n), y(n);
  bonus.Compute(probe.data(), n, false, x.data());
  restored.Compute(probe.data(), n, false, y.data());
  EXPECT_EQ(x, y);
}

TEST(EntropyBonusTest, SmallBatchesAndBadArguments) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  EntropyBonus bonus(2, 4, 3, 1);
  std::vector<float> s = GaussianStates(3, 2, 1), b(3, 9.0f);
  bonus.Compute(s.data(), 3, true, b.data());  // n < k + 1: no neighbour to measure
  for (float x : b) EXPECT_EQ(x, 0.0f);
  EXPECT_DEATH(bonus.Compute(s.data(), -1, true, b.data()), "check failed");
  EXPECT_DEATH(EntropyBonus(0, 4, 3, 1), "check failed");
  EXPECT_DEATH(EntropyBonus(2, 4, 0, 1), "check failed");
  std::vector<double> state = bonus.State();
  ASSERT_EQ(state.size(), 3u + 4 * 2);
  EXPECT_EQ(bonus.SetState({1.0, 0.0, 0.0}).code(), util::StatusCode::kDataLoss);
  state[0] = -1;
  EXPECT_EQ(bonus.SetState(state).code(), util::StatusCode::kDataLoss);
}

}  // namespace
}  // namespace dtd3::learner
