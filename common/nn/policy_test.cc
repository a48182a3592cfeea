#include "common/nn/policy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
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

TEST(PolicyNetworkTest, ParameterCountWithoutBuildingMatchesTheNetwork) {
  for (PolicyHead head : {PolicyHead::kDeterministic, PolicyHead::kGaussian}) {
    for (int obs : {1, 4, 44}) {
      for (int hidden : {1, 8, 64}) {
        EXPECT_EQ(PolicyParameterCount(obs, 2, hidden, head), PolicyNetwork(obs, 2, hidden, 0, head).num_parameters())
            << obs << " " << hidden;
      }
    }
  }
  EXPECT_EQ(PolicyParameterCount(0, 2, 8), 0u);
  EXPECT_EQ(PolicyParameterCount(4, -1, 8), 0u);
  EXPECT_EQ(PolicyParameterCount(4, 2, 0), 0u);
  EXPECT_EQ(PolicyParameterCount(4, 2, 8, static_cast<PolicyHead>(7)), 0u);
  // Large: computed, never allocated; beyond 2^62 floats, 0.
  EXPECT_EQ(PolicyParameterCount(1, 1, 1 << 20), 1099515822083u);
  EXPECT_EQ(PolicyParameterCount(1, 1, 2147483647), 0u);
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
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  PolicyNetwork net(4, 2, 8);
  const std::vector<float> before = net.FlatParameters();
  std::vector<float> wrong(before.size() + 1, 0.5f);
  EXPECT_DEATH(net.LoadFlatParameters(wrong), "check failed");
  EXPECT_EQ(net.FlatParameters(), before);
  EXPECT_DEATH(PolicyNetwork(0, 2, 8), "check failed");
  float out[2];
  EXPECT_DEATH(net.Forward(nullptr, -1, out), "check failed");
}

TEST(PolicyNetworkTest, LayoutHashDependsOnShapeOnly) {
  EXPECT_EQ(PolicyNetwork(44, 2, 256, 1).LayoutHash(), PolicyNetwork(44, 2, 256, 2).LayoutHash());
  EXPECT_NE(PolicyNetwork(44, 2, 256).LayoutHash(), PolicyNetwork(44, 2, 128).LayoutHash());
  EXPECT_NE(PolicyNetwork(44, 2, 256).LayoutHash(), PolicyNetwork(29, 2, 256).LayoutHash());
  EXPECT_NE(PolicyNetwork(44, 2, 256).LayoutHash(), PolicyNetwork(44, 3, 256).LayoutHash());
}

// The hash of the deterministic head is the one every earlier build
// computed (FNV-1a 64 over the layout string), so old checkpoints and
// actors keep matching.
TEST(PolicyNetworkTest, DeterministicLayoutHashIsUnchanged) {
  const std::string layout =
      "policy:obsnorm;obs=5;act=2;hidden=8;fc1.weight:8x5;fc1.bias:8;fc2.weight:8x8;fc2.bias:8;fc3.weight:2x8;"
      "fc3.bias:2;";
  uint64_t hash = 14695981039346656037ULL;
  for (unsigned char c : layout) {
    hash ^= c;
    hash *= 1099511628211ULL;
  }
  EXPECT_EQ(PolicyNetwork(5, 2, 8).LayoutHash(), hash);
}

// ------------------------------------------------------- Gaussian head

// A Gaussian-head network whose output is the constant y = [mean, log_std]
// (every weight 0, fc3.bias = y).
PolicyNetwork ConstantGaussian(int obs_dim, const std::vector<float>& mean, const std::vector<float>& log_std,
                               int hidden = 8) {
  const int act = static_cast<int>(mean.size());
  PolicyNetwork net(obs_dim, act, hidden, 0, PolicyHead::kGaussian);
  std::vector<float> flat(net.num_parameters(), 0.0f);
  for (int i = 0; i < obs_dim; ++i) flat[obs_dim + i] = 1.0f;  // 1/std of the identity normalisation
  const size_t bias = flat.size() - 2 * act;
  for (int j = 0; j < act; ++j) {
    flat[bias + j] = mean[j];
    flat[bias + act + j] = log_std[j];
  }
  net.LoadFlatParameters(flat);
  return net;
}

TEST(PolicyNetworkTest, GaussianHeadHasTwiceTheOutputsAndItsOwnHash) {
  PolicyNetwork g(44, 2, 256, 0, PolicyHead::kGaussian);
  EXPECT_EQ(g.head(), PolicyHead::kGaussian);
  EXPECT_EQ(g.act_dim(), 2);
  EXPECT_EQ(g.num_parameters(), size_t{2 * 44 + 44 * 256 + 256 + 256 * 256 + 256 + 256 * 4 + 4});
  EXPECT_EQ(g.FlatParameters().size(), g.num_parameters());
  EXPECT_NE(g.LayoutHash(), PolicyNetwork(44, 2, 256).LayoutHash());
  // Not even a deterministic policy with the same number of outputs matches.
  EXPECT_NE(g.LayoutHash(), PolicyNetwork(44, 4, 256).LayoutHash());
  EXPECT_EQ(g.LayoutHash(), PolicyNetwork(44, 2, 256, 9, PolicyHead::kGaussian).LayoutHash());
  EXPECT_EQ(PolicyNetwork(44, 2, 256).head(), PolicyHead::kDeterministic);
  EXPECT_STREQ(PolicyHeadName(PolicyHead::kGaussian), "gaussian");
  EXPECT_EQ(ParsePolicyHead("deterministic"), PolicyHead::kDeterministic);
  EXPECT_EQ(ParsePolicyHead("beta"), std::nullopt);
}

TEST(PolicyNetworkTest, GaussianForwardIsTanhOfTheMeanAndZeroNormalsSampleIt) {
  const PolicyNetwork c = ConstantGaussian(3, {0.5f, -1.5f}, {0.0f, -1.0f});
  const std::vector<float> obs = RandomObs(4, 3, 5);
  std::vector<float> a(8), s(8), zeros(8, 0.0f);
  c.Forward(obs.data(), 4, a.data());
  for (int i = 0; i < 4; ++i) {
    EXPECT_FLOAT_EQ(a[2 * i], std::tanh(0.5f));
    EXPECT_FLOAT_EQ(a[2 * i + 1], std::tanh(-1.5f));
  }
  // A trained-like network (random weights): zero normals give Forward bit for bit.
  PolicyNetwork net(6, 2, 16, /*seed=*/3, PolicyHead::kGaussian);
  const std::vector<float> obs6 = RandomObs(4, 6, 6);
  net.Forward(obs6.data(), 4, a.data());
  net.Sample(obs6.data(), 4, zeros.data(), s.data());
  EXPECT_EQ(a, s);
  std::vector<float> ones(8, 1.0f);
  net.Sample(obs6.data(), 4, ones.data(), s.data());
  EXPECT_NE(a, s);
}

TEST(PolicyNetworkTest, GaussianSamplesHaveThePolicysMeanAndClampedStd) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  // log_std 10 is clamped to kGaussianLogStdMax (std e^2); log_std -20 to e^-5.
  const PolicyNetwork c = ConstantGaussian(2, {0.2f, -0.1f, 0.0f}, {std::log(0.3f), 10.0f, -20.0f});
  const int n = 4000;
  std::mt19937 rng(11);
  std::normal_distribution<float> normal;
  std::vector<float> eps(n * 3), act(n * 3), obs(n * 2, 0.5f);
  for (float& e : eps) e = normal(rng);
  c.Sample(obs.data(), n, eps.data(), act.data());
  const float stds[3] = {0.3f, std::exp(kGaussianLogStdMax), std::exp(kGaussianLogStdMin)};
  const float means[3] = {0.2f, -0.1f, 0.0f};
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < n; i += 397) {
      // Exactly the reparameterised draw.
      EXPECT_NEAR(act[3 * i + j], std::tanh(means[j] + stds[j] * eps[3 * i + j]), 1e-5f) << i << " " << j;
    }
  }
  double sum = 0, sq = 0;
  for (int i = 0; i < n; ++i) {
    const double u = std::atanh(std::clamp(static_cast<double>(act[3 * i]), -0.999999, 0.999999));
    sum += u;
    sq += u * u;
  }
  const double mean = sum / n, std = std::sqrt(sq / n - mean * mean);
  EXPECT_NEAR(mean, 0.2, 0.02);
  EXPECT_NEAR(std, 0.3, 0.02);
  PolicyNetwork det(2, 3, 8);
  EXPECT_DEATH(det.Sample(obs.data(), 1, eps.data(), act.data()), "check failed");
  EXPECT_DEATH(c.Sample(obs.data(), -1, eps.data(), act.data()), "check failed");
}

TEST(PolicyNetworkTest, SetTorchThreadsValidates) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  EXPECT_DEATH(SetTorchThreads(0), "check failed");
  SetTorchThreads(1);
  SetTorchThreads(1);  // a second call is allowed (inter-op is set once)
}

}  // namespace
}  // namespace dtd3::nn
