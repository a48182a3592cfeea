#include "common/nn/policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace dtd3::nn {
namespace {

std::vector<float> RandomObs(int batch, int obs_dim, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 3.0f);
  std::vector<float> obs(static_cast<size_t>(batch) * obs_dim);
  for (float& x : obs) x = normal(rng);
  return obs;
}

TEST(PolicyNetworkTest, ParameterCountMatchesArchitecture) {
  PolicyNetwork net(44, 2, 256);
  EXPECT_EQ(net.num_parameters(), size_t{2 * 44 + 44 * 256 + 256 + 256 * 256 + 256 + 256 * 2 + 2});
  EXPECT_EQ(net.FlatParameters().size(), net.num_parameters());
}

TEST(PolicyNetworkTest, ForwardIsBatchedAndBoundedByTanh) {
  PolicyNetwork net(5, 3, 32, /*seed=*/7);
  const int batch = 16;
  const std::vector<float> obs = RandomObs(batch, 5, 1);
  std::vector<float> act(batch * 3, 99.0f);
  net.Forward(obs.data(), batch, act.data());
  for (float a : act) {
    EXPECT_GE(a, -1.0f);
    EXPECT_LE(a, 1.0f);
  }
  // Row i of a batched call equals a batch-of-one call on row i.
  for (int i = 0; i < batch; ++i) {
    float single[3];
    net.Forward(obs.data() + i * 5, 1, single);
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(single[j], act[i * 3 + j], 1e-6f);
  }
}

TEST(PolicyNetworkTest, FlatParametersRoundTripGivesIdenticalOutputs) {
  PolicyNetwork source(6, 2, 16, /*seed=*/1);
  PolicyNetwork target(6, 2, 16, /*seed=*/2);
  const std::vector<float> obs = RandomObs(8, 6, 3);
  std::vector<float> a_src(16), a_tgt(16);
  source.Forward(obs.data(), 8, a_src.data());
  target.Forward(obs.data(), 8, a_tgt.data());
  EXPECT_NE(a_src, a_tgt);  // different seeds, different weights

  target.LoadFlatParameters(source.FlatParameters());
  EXPECT_EQ(target.FlatParameters(), source.FlatParameters());
  target.Forward(obs.data(), 8, a_tgt.data());
  EXPECT_EQ(a_src, a_tgt);  // bit-exact
}

TEST(PolicyNetworkTest, FlatOrderIsFc1WeightFirst) {
  PolicyNetwork net(3, 1, 4);
  std::vector<float> flat(net.num_parameters(), 0.0f);
  flat[0] = 1.0f;  // fc1.weight[0][0]
  net.LoadFlatParameters(flat);
  EXPECT_EQ(net.FlatParameters(), flat);
  // All-zero except one first-layer weight: the output is tanh(0) = 0.
  const float obs[3] = {1.0f, 2.0f, 3.0f};
  float a = 1.0f;
  net.Forward(obs, 1, &a);
  EXPECT_EQ(a, 0.0f);
}

TEST(PolicyNetworkTest, RejectsWrongSizeWithoutChangingWeights) {
  PolicyNetwork net(4, 2, 8);
  const std::vector<float> before = net.FlatParameters();
  std::vector<float> wrong(before.size() + 1, 0.5f);
  EXPECT_THROW(net.LoadFlatParameters(wrong), std::invalid_argument);
  EXPECT_EQ(net.FlatParameters(), before);
  EXPECT_THROW(PolicyNetwork(0, 2, 8), std::invalid_argument);
  float out[2];
  EXPECT_THROW(net.Forward(nullptr, -1, out), std::invalid_argument);
}

TEST(PolicyNetworkTest, LayoutHashDependsOnShapeOnly) {
  EXPECT_EQ(PolicyNetwork(44, 2, 256, 1).LayoutHash(), PolicyNetwork(44, 2, 256, 2).LayoutHash());
  EXPECT_NE(PolicyNetwork(44, 2, 256).LayoutHash(), PolicyNetwork(44, 2, 128).LayoutHash());
  EXPECT_NE(PolicyNetwork(44, 2, 256).LayoutHash(), PolicyNetwork(29, 2, 256).LayoutHash());
  EXPECT_NE(PolicyNetwork(44, 2, 256).LayoutHash(), PolicyNetwork(44, 3, 256).LayoutHash());
}

TEST(PolicyNetworkTest, SetTorchThreadsValidates) {
  EXPECT_THROW(SetTorchThreads(0), std::invalid_argument);
  SetTorchThreads(1);
  SetTorchThreads(1);  // a second call is allowed (inter-op is set once)
}

}  // namespace
}  // namespace dtd3::nn
