// The torch-free PolicyNetwork (policy_lean.cc, dtd3_nn_lean) in a binary
// that links no LibTorch: the flat vector, the layout hash the LibTorch build
// computes, a forward pass checked by hand, the set encoder's refusal, and
// the threading and allocation contracts of policy.h. policy_layout_test.cc
// compares its forward (mlp_forward.h) with the LibTorch build's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/nn/policy.h"
#include "common/nn/policy_layout.h"
#include "common/nn/set_encoder_forward.h"
#include "common/util/alloc_counter_test_util.h"
#include "common/util/fnv1a.h"
#include "common/util/loaded_libraries.h"

namespace dtd3::nn {
namespace {

TEST(PolicyLeanTest, LibTorchIsNotLoaded) {
  EXPECT_NE(util::FirstMappedLibrary({"libopenblas"}), "") << "reads the shared libraries of the process";
  EXPECT_EQ(util::MappedLibTorch(), "");
}

std::vector<float> RandomVector(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<float> v(n);
  for (float& x : v) x = normal(rng);
  return v;
}

TEST(PolicyLeanTest, FlatParametersRoundTripAndCountsAreTheLayouts) {
  for (PolicyHead head : {PolicyHead::kDeterministic, PolicyHead::kGaussian}) {
    PolicyNetwork net(44, 2, 64, 1, head);
    EXPECT_EQ(net.num_parameters(), PolicyParameterCount(44, 2, 64, head));
    EXPECT_EQ(net.FlatParameters().size(), net.num_parameters());
    const std::vector<float> flat = RandomVector(net.num_parameters(), 5);
    net.LoadFlatParameters(flat);
    EXPECT_EQ(net.FlatParameters(), flat);
    EXPECT_EQ(net.obs_dim(), 44);
    EXPECT_EQ(net.act_dim(), 2);
    EXPECT_EQ(net.hidden(), 64);
    EXPECT_EQ(net.head(), head);
    EXPECT_EQ(net.network(), NetworkKind::kMlp);
  }
  // The set encoder's count needs no LibTorch either (checkpoint loaders).
  EXPECT_GT(PolicyParameterCount(72, 2, 64, PolicyHead::kDeterministic, NetworkKind::kSetEncoder), 0u);
  EXPECT_EQ(ParseNetworkKind("set_encoder"), NetworkKind::kSetEncoder);
  EXPECT_EQ(ParsePolicyHead("gaussian"), PolicyHead::kGaussian);
}

// policy_test.cc's string: the hash the LibTorch build and every earlier
// build computed for this shape.
TEST(PolicyLeanTest, LayoutHashIsTheLibTorchBuilds) {
  const std::string layout =
      "policy:obsnorm;obs=5;act=2;hidden=8;fc1.weight:8x5;fc1.bias:8;fc2.weight:8x8;fc2.bias:8;fc3.weight:2x8;"
      "fc3.bias:2;";
  EXPECT_EQ(PolicyNetwork(5, 2, 8).LayoutHash(), util::Fnv1a(layout));
  for (PolicyHead head : {PolicyHead::kDeterministic, PolicyHead::kGaussian}) {
    EXPECT_EQ(PolicyNetwork(44, 2, 256, 0, head).LayoutHash(), PolicyLayoutHashFor(44, 2, 256, head));
  }
  EXPECT_NE(PolicyNetwork(44, 2, 256, 0, PolicyHead::kGaussian).LayoutHash(), PolicyNetwork(44, 4, 256).LayoutHash());
}

// obs 2, hidden 2, act 1, every weight chosen; the expected action is
// computed here in double.
TEST(PolicyLeanTest, ForwardMatchesAHandComputedNetwork) {
  for (PolicyHead head : {PolicyHead::kDeterministic, PolicyHead::kGaussian}) {
    const int out = head == PolicyHead::kGaussian ? 2 : 1;
    PolicyNetwork net(2, 1, 2, 0, head);
    const double mean[2] = {1.0, -2.0}, inv_std[2] = {0.5, 4.0};
    const double w1[2][2] = {{1.0, -1.0}, {0.5, 2.0}}, b1[2] = {0.1, -0.2};
    const double w2[2][2] = {{-1.0, 0.5}, {1.5, 1.0}}, b2[2] = {0.3, 0.0};
    const double w3[2][2] = {{0.7, -0.4}, {0.2, 0.3}}, b3[2] = {0.05, 9.0};  // row 1: log_std (clamped to 2)
    std::vector<float> flat = {1.0f, -2.0f, 0.5f,  4.0f, 1.0f, -1.0f, 0.5f, 2.0f,
                               0.1f, -0.2f, -1.0f, 0.5f, 1.5f, 1.0f,  0.3f, 0.0f};
    for (int o = 0; o < out; ++o) flat.insert(flat.end(), {static_cast<float>(w3[o][0]), static_cast<float>(w3[o][1])});
    for (int o = 0; o < out; ++o) flat.push_back(static_cast<float>(b3[o]));
    ASSERT_EQ(flat.size(), net.num_parameters());
    net.LoadFlatParameters(flat);
    // The second value normalises to 4 (3 + 2) = 20, clipped to 5.
    const float obs[2][2] = {{3.0f, 3.0f}, {-1.0f, -2.25f}};
    float actions[2], samples[2];
    const float eps[2] = {0.5f, -1.0f};
    net.Forward(&obs[0][0], 2, actions);
    if (head == PolicyHead::kGaussian) net.Sample(&obs[0][0], 2, eps, samples);
    for (int r = 0; r < 2; ++r) {
      double x[2], h1[2], h2[2], y[2];
      for (int j = 0; j < 2; ++j) x[j] = std::clamp((obs[r][j] - mean[j]) * inv_std[j], -5.0, 5.0);
      for (int i = 0; i < 2; ++i) h1[i] = std::max(0.0, b1[i] + w1[i][0] * x[0] + w1[i][1] * x[1]);
      for (int i = 0; i < 2; ++i) h2[i] = std::max(0.0, b2[i] + w2[i][0] * h1[0] + w2[i][1] * h1[1]);
      for (int o = 0; o < out; ++o) y[o] = b3[o] + w3[o][0] * h2[0] + w3[o][1] * h2[1];
      EXPECT_NEAR(actions[r], std::tanh(y[0]), 1e-6) << PolicyHeadName(head) << " row " << r;
      if (head == PolicyHead::kGaussian) {
        const double std = std::exp(std::clamp(y[1], double{kGaussianLogStdMin}, double{kGaussianLogStdMax}));
        EXPECT_NEAR(samples[r], std::tanh(y[0] + std * eps[r]), 1e-6) << "row " << r;
      }
    }
  }
}

// The lean set encoder is SetEncoderForward over the flat vector
// (set_encoder_forward_test.cc holds that against the LibTorch module),
// with the LibTorch build's layout hash and count.
TEST(PolicyLeanTest, SetEncoderRunsSetEncoderForwardOnItsFlatVector) {
  for (const PolicyHead head : {PolicyHead::kDeterministic, PolicyHead::kGaussian}) {
    PolicyNetwork net(72, 2, 32, 5, head, NetworkKind::kSetEncoder);
    EXPECT_EQ(net.network(), NetworkKind::kSetEncoder);
    EXPECT_EQ(net.num_parameters(), PolicyParameterCount(72, 2, 32, head, NetworkKind::kSetEncoder));
    EXPECT_EQ(net.LayoutHash(), PolicyLayoutHashFor(72, 2, 32, head, NetworkKind::kSetEncoder));
    std::vector<float> flat = net.FlatParameters();
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-0.3f, 0.3f);
    for (size_t i = 2 * 72; i < flat.size(); ++i) flat[i] = u(rng);
    net.LoadFlatParameters(flat);
    SetEncoderForward reference(72, 2, 32, head);
    reference.Load(flat);
    // Rows with the first static and threat slots present (proximity > 0).
    std::vector<float> states(3 * 72);
    for (float& v : states) v = u(rng);
    for (int r = 0; r < 3; ++r) {
      for (int c = 38; c < 72; c += 4) states[r * 72 + c] = 0.5f + 0.1f * r;
    }
    std::vector<float> got(6), want(6), normals = {0.1f, -0.2f, 0.3f, 0.0f, 1.0f, -1.0f};
    net.Forward(states.data(), 3, got.data());
    reference.Forward(states.data(), 3, want.data());
    EXPECT_EQ(got, want) << PolicyHeadName(head);
    if (head == PolicyHead::kGaussian) {
      net.Sample(states.data(), 3, normals.data(), got.data());
      reference.Sample(states.data(), 3, normals.data(), want.data());
      EXPECT_EQ(got, want);
    }
  }
}

TEST(PolicyLeanTest, ChecksLikeTheLibTorchBuild) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // OpenBLAS may have threads: re-run, no bare fork
  PolicyNetwork net(4, 2, 8);
  const std::vector<float> before = net.FlatParameters();
  EXPECT_DEATH(net.LoadFlatParameters(std::vector<float>(before.size() + 1, 0.5f)), "check failed");
  EXPECT_EQ(net.FlatParameters(), before);
  EXPECT_DEATH(PolicyNetwork(0, 2, 8), "check failed");
  EXPECT_DEATH(PolicyNetwork(4, 0, 8), "check failed");
  float out[4] = {};
  const float obs[4] = {};
  EXPECT_DEATH(net.Forward(obs, -1, out), "check failed");
  EXPECT_DEATH(net.Sample(obs, 1, obs, out), "check failed");  // deterministic head
  net.Forward(obs, 0, out);                                    // a no-op
  EXPECT_DEATH(SetTorchThreads(0), "check failed");
  SetTorchThreads(1);
}

// PyTorch's default init distribution (U(+-1/sqrt(fan_in)) for weights and
// biases), identity normalisation, reproducible per seed.
TEST(PolicyLeanTest, InitialWeightsHaveTorchsDefaultDistribution) {
  const int obs = 16, hidden = 64;
  const std::vector<float> a = PolicyNetwork(obs, 2, hidden, 1).FlatParameters();
  EXPECT_EQ(a, PolicyNetwork(obs, 2, hidden, 1).FlatParameters());
  EXPECT_NE(a, PolicyNetwork(obs, 2, hidden, 2).FlatParameters());
  for (int j = 0; j < obs; ++j) {
    EXPECT_EQ(a[j], 0.0f);
    EXPECT_EQ(a[obs + j], 1.0f);
  }
  size_t at = 2 * obs;
  for (const util::ParameterShape& p : MlpParameterShapes(obs, hidden, 2)) {
    const int fan_in = p.name.rfind("fc1", 0) == 0 ? obs : hidden;
    const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
    double lo = 1, hi = -1;
    for (size_t i = 0; i < p.numel(); ++i, ++at) {
      lo = std::min(lo, static_cast<double>(a[at]));
      hi = std::max(hi, static_cast<double>(a[at]));
    }
    EXPECT_GE(lo, -bound) << p.name;
    EXPECT_LE(hi, bound) << p.name;
    if (p.numel() >= 64) {  // spread over the interval, not a constant
      EXPECT_LT(lo, -0.8 * bound) << p.name;
      EXPECT_GT(hi, 0.8 * bound) << p.name;
    }
  }
  EXPECT_EQ(at, a.size());
}

// policy.h: Forward may run concurrently with Forward (per-thread scratch).
// Each thread runs its own batch size, so the threads' scratch buffers differ
// in size; its reference is the single-threaded call with that batch
// (OpenBLAS may round rows differently for another number of rows).
TEST(PolicyLeanTest, ConcurrentForwardsGiveTheSingleThreadedActions) {
  PolicyNetwork net(44, 2, 256, 3, PolicyHead::kGaussian);
  const int batch = 32, threads_n = 4;
  const std::vector<float> obs = RandomVector(static_cast<size_t>(batch) * 44, 9);
  std::vector<std::vector<float>> expected(threads_n), got(threads_n);
  for (int t = 0; t < threads_n; ++t) {
    expected[t].resize(2 * (batch - 7 * t));
    got[t].resize(expected[t].size());
    net.Forward(obs.data(), batch - 7 * t, expected[t].data());
  }
  std::vector<int> mismatches(threads_n, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < threads_n; ++t) {
    threads.emplace_back([&, t] {
      for (int r = 0; r < 200; ++r) {
        net.Forward(obs.data(), batch - 7 * t, got[t].data());
        mismatches[t] += got[t] != expected[t];
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (int t = 0; t < threads_n; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

TEST(PolicyLeanTest, ForwardAndSampleDoNotAllocateAfterWarmUp) {
  PolicyNetwork net(87, 2, 256, 4, PolicyHead::kGaussian);
  const int max_batch = 64;
  const std::vector<float> obs = RandomVector(static_cast<size_t>(max_batch) * 87, 1);
  const std::vector<float> eps = RandomVector(2 * max_batch, 2);
  std::vector<float> act(2 * max_batch);
  net.Forward(obs.data(), max_batch, act.data());  // warm-up: the largest batch
  const long before = dtd3::testing::Allocations();
  double sink = 0;
  for (int r = 0; r < 20; ++r) {
    for (int batch : {1, 16, 64}) {
      net.Forward(obs.data(), batch, act.data());
      sink += act[0];
      net.Sample(obs.data(), batch, eps.data(), act.data());
      sink += act[1];
    }
  }
  EXPECT_EQ(dtd3::testing::Allocations() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace dtd3::nn
