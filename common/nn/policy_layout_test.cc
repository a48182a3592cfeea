// policy_layout.h and mlp_forward.h, the torch-free code both PolicyNetwork
// builds share, against the LibTorch modules (network.h) and the LibTorch
// PolicyNetwork: the same parameter names and shapes, counts and layout
// hashes (the hashes as every earlier build computed them, from the
// modules' named_parameters), and the same actions from the same flat
// vector.
#include "common/nn/policy_layout.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "common/nn/mlp_forward.h"
#include "common/nn/network.h"
#include "common/nn/obs_normalizer.h"
#include "common/nn/policy.h"
#include "common/nn/set_encoder_test_util.h"
#include "common/util/fnv1a.h"

namespace dtd3::nn {
namespace {

std::vector<util::ParameterShape> ShapesOf(const torch::nn::Module& module) {
  std::vector<util::ParameterShape> shapes;
  for (const auto& item : module.named_parameters()) shapes.push_back({item.key(), item.value().sizes().vec()});
  return shapes;
}

// The hash as policy.cc and network.cc computed it before policy_layout.h:
// the prefix, then every named parameter of the torch module.
uint64_t ModuleHash(const std::string& prefix, const torch::nn::Module& module) {
  std::string layout = prefix;
  for (const auto& item : module.named_parameters()) {
    layout += item.key() + ":";
    for (int64_t d = 0; d < item.value().dim(); ++d) layout += (d ? "x" : "") + std::to_string(item.value().size(d));
    layout += ";";
  }
  return util::Fnv1a(layout);
}

std::string Prefix(NetworkKind network, PolicyHead head, int obs, int act, int hidden) {
  return std::string("policy:obsnorm;") + (network == NetworkKind::kSetEncoder ? "network=set_encoder;" : "") +
         (head == PolicyHead::kGaussian ? "head=gaussian;" : "") + "obs=" + std::to_string(obs) +
         ";act=" + std::to_string(act) + ";hidden=" + std::to_string(hidden) + ";";
}

struct Case {
  NetworkKind network;
  int obs, act, hidden;
};

const Case kCases[] = {{NetworkKind::kMlp, 5, 2, 8},
                       {NetworkKind::kMlp, 44, 2, 256},
                       {NetworkKind::kMlp, 87, 3, 64},
                       {NetworkKind::kSetEncoder, testing::EncoderStateDim(false), 2, 32},
                       {NetworkKind::kSetEncoder, testing::EncoderStateDim(true), 2, 64}};

TEST(PolicyLayoutTest, NamesShapesCountsAndHashesAreTheTorchModules) {
  for (const Case& c : kCases) {
    for (PolicyHead head : {PolicyHead::kDeterministic, PolicyHead::kGaussian}) {
      const std::string what = std::string(NetworkKindName(c.network)) + " " + PolicyHeadName(head) + " obs " +
                               std::to_string(c.obs) + " hidden " + std::to_string(c.hidden);
      // The module PolicyNetwork builds.
      const Network net(c.network, c.obs, /*act_in=*/0, c.hidden, PolicyHeadOutputs(c.act, head));
      const std::vector<util::ParameterShape> layout = PolicyParameterShapes(c.obs, c.act, c.hidden, head, c.network);
      EXPECT_EQ(ShapesOf(*net), layout) << what;
      const PolicyNetwork policy(c.obs, c.act, c.hidden, 3, head, c.network);
      EXPECT_EQ(policy.num_parameters(), 2 * static_cast<size_t>(c.obs) + util::CountParameters(layout)) << what;
      EXPECT_EQ(PolicyParameterCount(c.obs, c.act, c.hidden, head, c.network), policy.num_parameters()) << what;
      EXPECT_EQ(PolicyParameterCount(net), policy.num_parameters()) << what;
      const uint64_t old_hash = ModuleHash(Prefix(c.network, head, c.obs, c.act, c.hidden), *net);
      EXPECT_EQ(policy.LayoutHash(), old_hash) << what;
      EXPECT_EQ(PolicyLayoutHash(net, head), old_hash) << what;
      EXPECT_EQ(PolicyLayoutHashFor(c.obs, c.act, c.hidden, head, c.network), old_hash) << what;
    }
  }
  // Critics (act_in > 0) of both kinds: the learner's modules.
  for (NetworkKind kind : {NetworkKind::kMlp, NetworkKind::kSetEncoder}) {
    const int obs = testing::EncoderStateDim(false);
    const Network critic(kind, obs, /*act_in=*/2, 32, 1);
    const std::vector<util::ParameterShape> layout =
        kind == NetworkKind::kMlp ? MlpParameterShapes(obs + 2, 32, 1) : SetEncoderParameterShapes(obs, 2, 32, 1);
    EXPECT_EQ(ShapesOf(*critic), layout) << NetworkKindName(kind);
    EXPECT_EQ(CountParameters(critic), util::CountParameters(layout)) << NetworkKindName(kind);
  }
  EXPECT_EQ(static_cast<size_t>(SetEncoderParameterCount(testing::EncoderStateDim(true), 2, 32, 1)),
            util::CountParameters(SetEncoderParameterShapes(testing::EncoderStateDim(true), 2, 32, 1)));
}

// A flat vector with every part exercised: statistics that push many
// normalised values beyond +-kObsNormClip, weights of std 1/sqrt(fan_in)
// (torch's init has 0.58/sqrt(fan_in)), and (Gaussian head) log_std biases
// beyond both clamp bounds.
std::vector<float> RandomFlat(const PolicyNetwork& policy, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  const int d = policy.obs_dim(), h = policy.hidden(), act = policy.act_dim();
  std::vector<float> flat(policy.num_parameters());
  for (int j = 0; j < d; ++j) {
    flat[j] = normal(rng);
    flat[d + j] = std::exp(1.5f * normal(rng));
  }
  for (size_t i = 2 * d; i < flat.size(); ++i) {
    flat[i] = normal(rng) / std::sqrt(static_cast<float>(i < 2 * d + static_cast<size_t>(h) * (d + 1) ? d : h));
  }
  if (policy.head() == PolicyHead::kGaussian) {
    float* log_std_bias = flat.data() + flat.size() - act;
    for (int j = 0; j < act; ++j) log_std_bias[j] = j % 2 ? 8.0f : -9.0f;
  }
  return flat;
}

std::vector<float> RandomObs(int batch, int obs_dim, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 10.0f);
  std::vector<float> obs(static_cast<size_t>(batch) * obs_dim);
  for (float& x : obs) x = normal(rng);
  return obs;
}

double MaxAbsDiff(const std::vector<float>& a, const std::vector<float>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(static_cast<double>(a[i]) - b[i]));
  return m;
}

TEST(MlpForwardTest, GivesTheTorchPolicysActionsForBothHeads) {
  SetTorchThreads(1);
  MlpScratch scratch;
  int clipped = 0, saturated = 0, actions = 0;
  double worst = 0;
  for (PolicyHead head : {PolicyHead::kDeterministic, PolicyHead::kGaussian}) {
    for (const Case& c : {kCases[0], kCases[1], kCases[2]}) {
      PolicyNetwork torch_policy(c.obs, c.act, c.hidden, 1, head);
      const std::vector<float> flat = RandomFlat(torch_policy, 7 + c.obs);
      torch_policy.LoadFlatParameters(flat);
      const MlpPolicyDims dims{c.obs, c.act, c.hidden, head};
      for (int batch : {1, 16, 64}) {
        const std::string what =
            std::string(PolicyHeadName(head)) + " obs " + std::to_string(c.obs) + " batch " + std::to_string(batch);
        const std::vector<float> obs = RandomObs(batch, c.obs, batch + c.hidden);
        for (size_t i = 0; i < obs.size(); ++i) {
          const int j = static_cast<int>(i % c.obs);
          clipped += std::abs((obs[i] - flat[j]) * flat[c.obs + j]) > kObsNormClip;
        }
        std::vector<float> expected(static_cast<size_t>(batch) * c.act), actual(expected.size(), 9.0f);
        torch_policy.Forward(obs.data(), batch, expected.data());
        MlpPolicyForward(dims, flat.data(), obs.data(), batch, nullptr, &scratch, actual.data());
        worst = std::max(worst, MaxAbsDiff(expected, actual));
        EXPECT_LE(MaxAbsDiff(expected, actual), 1e-5) << what;
        for (float a : expected) saturated += std::abs(a) > 0.999f;
        actions += static_cast<int>(expected.size());
        if (head != PolicyHead::kGaussian) continue;
        std::mt19937 rng(batch);
        std::normal_distribution<float> normal;
        std::vector<float> eps(expected.size());
        for (float& e : eps) e = normal(rng);
        torch_policy.Sample(obs.data(), batch, eps.data(), expected.data());
        MlpPolicyForward(dims, flat.data(), obs.data(), batch, eps.data(), &scratch, actual.data());
        worst = std::max(worst, MaxAbsDiff(expected, actual));
        EXPECT_LE(MaxAbsDiff(expected, actual), 1e-5) << what << " (sample)";
      }
    }
  }
  std::printf("max |torch - mlp_forward| %.3g over %d actions (%d saturated)\n", worst, actions, saturated);
  EXPECT_GT(clipped, 100);                       // the clip really was exercised
  EXPECT_LT(saturated, actions / 2) << actions;  // and most actions are not +-1 (where any network would agree)
}

// Not a benchmark (no assertion): the actor's tick (batch 16-64, hidden
// 256) on both builds, one thread.
TEST(MlpForwardTest, PrintsTheForwardTimeAgainstTorch) {
  SetTorchThreads(1);
  for (int batch : {16, 64}) {
    for (int obs_dim : {44, 87}) {
      const int reps = 1000;
      PolicyNetwork torch_policy(obs_dim, 2, 256, 1);
      const std::vector<float> flat = torch_policy.FlatParameters();
      const std::vector<float> obs = RandomObs(batch, obs_dim, 3);
      std::vector<float> act(2 * batch);
      MlpScratch scratch;
      const MlpPolicyDims dims{obs_dim, 2, 256, PolicyHead::kDeterministic};
      auto time_us = [&](auto&& forward) {
        for (int r = 0; r < 50; ++r) forward();
        const auto start = std::chrono::steady_clock::now();
        for (int r = 0; r < reps; ++r) forward();
        return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count() / reps;
      };
      const double torch_us = time_us([&] { torch_policy.Forward(obs.data(), batch, act.data()); });
      const double lean_us =
          time_us([&] { MlpPolicyForward(dims, flat.data(), obs.data(), batch, nullptr, &scratch, act.data()); });
      std::printf("PolicyNetwork forward batch %d obs %d hidden 256: torch %.1f us, mlp_forward %.1f us\n", batch,
                  obs_dim, torch_us, lean_us);
    }
  }
}

}  // namespace
}  // namespace dtd3::nn
