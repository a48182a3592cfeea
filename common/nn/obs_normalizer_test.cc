#include "common/nn/obs_normalizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "common/nn/policy.h"

namespace dtd3::nn {
namespace {

TEST(ObsNormalizerTest, StartsAsIdentityUpToTheClip) {
  ObsNormalizer norm(3);
  const std::vector<float> in = {0.5f, -2.0f, 9.0f};
  std::vector<float> out(3);
  norm.Apply(in.data(), 1, out.data());
  EXPECT_EQ(out[0], 0.5f);
  EXPECT_EQ(out[1], -2.0f);
  EXPECT_EQ(out[2], kObsNormClip);
}

TEST(ObsNormalizerTest, BatchedUpdatesGiveTheMomentsOfAllRows) {
  // Two features: N(10, 2^2) and a constant (an empty obstacle slot).
  std::mt19937 rng(3);
  std::normal_distribution<float> normal(10.0f, 2.0f);
  std::vector<float> rows;
  ObsNormalizer norm(2);
  double sum = 0, sum2 = 0;
  const int batches = 50, n = 64;
  for (int b = 0; b < batches; ++b) {
    rows.clear();
    for (int i = 0; i < n; ++i) {
      const float x = normal(rng);
      sum += x;
      sum2 += double{x} * x;
      rows.push_back(x);
      rows.push_back(2.0f);
    }
    norm.Update(rows.data(), n);
  }
  const double count = batches * n;
  const double mean = sum / count;
  const double var = sum2 / count - mean * mean;
  EXPECT_EQ(norm.count(), count);
  EXPECT_NEAR(norm.mean()[0], mean, 1e-4);
  EXPECT_NEAR(1.0 / norm.inv_std()[0], std::sqrt(var), 1e-3);
  EXPECT_NEAR(norm.mean()[1], 2.0, 1e-6);
  EXPECT_NEAR(1.0 / norm.inv_std()[1], kObsNormMinStd, 1e-6);  // floored, not 1/0
  const float probe[2] = {static_cast<float>(mean + std::sqrt(var)), 2.0f};
  float out[2];
  norm.Apply(probe, 1, out);
  EXPECT_NEAR(out[0], 1.0f, 1e-3);
  EXPECT_EQ(out[1], 0.0f);
}

TEST(ObsNormalizerTest, StateRoundTripRestoresTheMap) {
  ObsNormalizer a(2), b(2);
  const float rows[6] = {1, 2, 3, 5, -1, 0};
  a.Update(rows, 3);
  ASSERT_TRUE(b.SetState(a.State()).ok());
  EXPECT_EQ(b.count(), a.count());
  EXPECT_EQ(b.mean(), a.mean());
  EXPECT_EQ(b.inv_std(), a.inv_std());
  EXPECT_EQ(b.SetState({1.0, 2.0}).code(), util::StatusCode::kDataLoss);
}

// The policy network applies exactly the normaliser's map before its MLP:
// loading statistics into the flat vector changes the action the same way
// as normalising the input by hand.
TEST(ObsNormalizerTest, PolicyNetworkAppliesTheStatisticsInItsFlatVector) {
  PolicyNetwork net(2, 2, 16, /*seed=*/5), reference(2, 2, 16, /*seed=*/5);
  ObsNormalizer norm(2);
  const float rows[8] = {1, 2, 3, 5, -1, 0, 4, 4};
  norm.Update(rows, 4);
  std::vector<float> flat = net.FlatParameters();
  std::copy(norm.mean().begin(), norm.mean().end(), flat.begin());
  std::copy(norm.inv_std().begin(), norm.inv_std().end(), flat.begin() + 2);
  net.LoadFlatParameters(flat);
  const float obs[2] = {2.5f, 1.0f};
  float normalised[2], a[2], b[2];
  norm.Apply(obs, 1, normalised);
  net.Forward(obs, 1, a);
  reference.Forward(normalised, 1, b);
  EXPECT_EQ(a[0], b[0]);
  EXPECT_EQ(a[1], b[1]);
}

}  // namespace
}  // namespace dtd3::nn
