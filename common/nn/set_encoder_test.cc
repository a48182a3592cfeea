// The set encoder as the actors run it (PolicyNetwork with
// NetworkKind::kSetEncoder, common/nn/network.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/env/types.h"
#include "common/nn/policy.h"
#include "common/nn/set_encoder_test_util.h"

namespace dtd3::nn {
namespace {

using testing::EncoderStateDim;
using testing::PermutedStates;
using testing::RandomEncoderStates;

constexpr NetworkKind kEnc = NetworkKind::kSetEncoder;

// A non-trivial normalisation (the global features are read normalised).
void RandomiseStatistics(PolicyNetwork* net, uint32_t seed) {
  std::vector<float> flat = net->FlatParameters();
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 0.5f);
  std::uniform_real_distribution<float> scale(0.5f, 2.0f);
  for (int i = 0; i < net->obs_dim(); ++i) {
    flat[i] = normal(rng);
    flat[net->obs_dim() + i] = scale(rng);
  }
  net->LoadFlatParameters(flat);
}

std::vector<float> Act(const PolicyNetwork& net, const std::vector<float>& states) {
  const int n = static_cast<int>(states.size()) / net.obs_dim();
  std::vector<float> a(static_cast<size_t>(n) * net.act_dim());
  net.Forward(states.data(), n, a.data());
  return a;
}

void ExpectNear(const std::vector<float>& a, const std::vector<float>& b, float tol) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], tol) << "at " << i;
}

float MaxAbsDiff(const std::vector<float>& a, const std::vector<float>& b) {
  float m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

TEST(SetEncoderPolicyTest, ParameterCountWithoutBuildingMatchesTheNetwork) {
  for (PolicyHead head : {PolicyHead::kDeterministic, PolicyHead::kGaussian}) {
    for (bool fused : {false, true}) {
      for (int hidden : {1, 8, 64}) {
        const int dim = EncoderStateDim(fused);
        EXPECT_EQ(PolicyParameterCount(dim, 2, hidden, head, kEnc),
                  PolicyNetwork(dim, 2, hidden, 0, head, kEnc).num_parameters())
            << dim << " " << hidden;
      }
    }
  }
  // 72 values, hidden 256: statistics, the two entity encoders, the head.
  const size_t expected = 2 * 72 + (6 * 64 + 64) + (64 * 64 + 64) + (9 * 64 + 64) + (64 * 64 + 64) +
                          (271 * 256 + 256) + (256 * 256 + 256) + (256 * 2 + 2);
  PolicyNetwork net(72, 2, 256, 0, PolicyHead::kDeterministic, kEnc);
  EXPECT_EQ(net.num_parameters(), expected);
  EXPECT_EQ(net.FlatParameters().size(), expected);
  EXPECT_EQ(net.network(), kEnc);
  EXPECT_EQ(PolicyNetwork(72, 2, 256).network(), NetworkKind::kMlp);
}

TEST(SetEncoderPolicyTest, TakesOnlyTheEgocentricStates) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  for (int dim : {29, 34, 44, 71, 73, 86, 88}) {
    EXPECT_FALSE(SetEncoderTakesStateDim(dim)) << dim;
    EXPECT_EQ(PolicyParameterCount(dim, 2, 8, PolicyHead::kDeterministic, kEnc), 0u) << dim;
    EXPECT_DEATH(PolicyNetwork(dim, 2, 8, 0, PolicyHead::kDeterministic, kEnc),
                 "state_dim \\(" + std::to_string(dim) + "\\) must be 72 \\(env.observation EGOCENTRIC\\) or 87")
        << dim;
  }
  EXPECT_TRUE(SetEncoderTakesStateDim(72));
  EXPECT_TRUE(SetEncoderTakesStateDim(87));
  EXPECT_EQ(PolicyParameterCount(72, 2, 8, PolicyHead::kDeterministic, static_cast<NetworkKind>(5)), 0u);
}

TEST(SetEncoderPolicyTest, ActionsAreInvariantToSlotPermutations) {
  for (bool fused : {false, true}) {
    for (PolicyHead head : {PolicyHead::kDeterministic, PolicyHead::kGaussian}) {
      SCOPED_TRACE(std::string(fused ? "fused" : "raw") + " " + PolicyHeadName(head));
      const int dim = EncoderStateDim(fused);
      PolicyNetwork net(dim, 2, 64, /*seed=*/3, head, kEnc);
      RandomiseStatistics(&net, 4);
      const std::vector<float> states = RandomEncoderStates(64, fused, 5);
      const std::vector<float> permuted = PermutedStates(states, fused, 6);
      ASSERT_NE(states, permuted);
      const std::vector<float> a = Act(net, states);
      ExpectNear(Act(net, permuted), a, 1e-5f);
      // Not trivially so: the actions differ from state to state.
      std::vector<float> first_row(a.size());
      for (size_t i = 0; i < a.size(); ++i) first_row[i] = a[i % 2];
      EXPECT_GT(MaxAbsDiff(a, first_row), 1e-3f);
      if (head == PolicyHead::kGaussian) {
        std::vector<float> normals(a.size()), s1(a.size()), s2(a.size());
        std::mt19937 rng(7);
        std::normal_distribution<float> normal;
        for (float& x : normals) x = normal(rng);
        net.Sample(states.data(), 64, normals.data(), s1.data());
        net.Sample(permuted.data(), 64, normals.data(), s2.data());
        ExpectNear(s2, s1, 1e-5f);
      }
    }
  }
}

TEST(SetEncoderPolicyTest, MovingPartOfASlotChangesTheActions) {
  // The fields of a slot are read together: swapping only the body-frame
  // fields of two present threats (not their world positions) is not a
  // permutation of the set, and the actions change.
  PolicyNetwork net(72, 2, 64, /*seed=*/3, PolicyHead::kDeterministic, kEnc);
  std::vector<float> states = RandomEncoderStates(2, false, 5);  // row 1: every slot present
  const std::vector<float> before = Act(net, states);
  float* row = states.data() + 72;
  for (int c = 0; c < env::kEgoDynamicStride; ++c) {
    std::swap(row[env::kObsEgoDynamic + c], row[env::kObsEgoDynamic + env::kEgoDynamicStride + c]);
  }
  const std::vector<float> after = Act(net, states);
  EXPECT_GT(std::abs(after[2] - before[2]) + std::abs(after[3] - before[3]), 1e-5f);
  EXPECT_EQ(after[0], before[0]);
  EXPECT_EQ(after[1], before[1]);
}

TEST(SetEncoderPolicyTest, EmptySlotsAndTheNearestThreatFieldsAreNotRead) {
  for (bool fused : {false, true}) {
    const int dim = EncoderStateDim(fused);
    PolicyNetwork net(dim, 2, 32, /*seed=*/8, PolicyHead::kDeterministic, kEnc);
    RandomiseStatistics(&net, 9);
    std::vector<float> states = RandomEncoderStates(32, fused, 10);
    const std::vector<float> a = Act(net, states);
    for (float x : a) EXPECT_TRUE(std::isfinite(x));  // row 0 has no entity at all
    // Another sentinel in the empty slots, other values in the nearest
    // threat's velocity and acceleration (25..28): the same actions, bit for bit.
    for (size_t r = 0; r < 32; ++r) {
      float* s = states.data() + r * dim;
      for (int i = 0; i < env::kStaticSlots; ++i) {
        if (s[env::kObsEgoStatic + env::kEgoStaticStride * i + 2] == 0) {
          s[env::kObsStatic + 2 * i] = s[env::kObsStatic + 2 * i + 1] = 7.5f;
        }
      }
      for (int j = 0; j < env::kDynamicSlots; ++j) {
        if (s[env::kObsEgoDynamic + env::kEgoDynamicStride * j + 2] == 0) {
          s[env::kObsDynamic + 2 * j] = s[env::kObsDynamic + 2 * j + 1] = -3.0f;
          if (fused) s[env::kObsDimEgocentric + 2 * j] = s[env::kObsDimEgocentric + 2 * j + 1] = 9.0f;
        }
      }
      for (int c = env::kObsNearestVelAcc; c < env::kObsHeading; ++c) s[c] += 1.5f;
    }
    EXPECT_EQ(Act(net, states), a) << (fused ? "fused" : "raw");
  }
}

TEST(SetEncoderPolicyTest, LayoutHashNamesTheNetworkSoMlpWeightsAreRejected) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  for (int dim : {72, 87}) {
    const PolicyNetwork enc(dim, 2, 256, 0, PolicyHead::kDeterministic, kEnc);
    const PolicyNetwork mlp(dim, 2, 256);
    EXPECT_NE(enc.LayoutHash(), mlp.LayoutHash()) << dim;
    EXPECT_EQ(enc.LayoutHash(), PolicyNetwork(dim, 2, 256, 9, PolicyHead::kDeterministic, kEnc).LayoutHash());
    EXPECT_NE(enc.LayoutHash(), PolicyNetwork(dim, 2, 128, 0, PolicyHead::kDeterministic, kEnc).LayoutHash());
    EXPECT_NE(enc.LayoutHash(), PolicyNetwork(dim, 2, 256, 0, PolicyHead::kGaussian, kEnc).LayoutHash());
    EXPECT_NE(enc.LayoutHash(), PolicyNetwork(dim, 2, 256, 0, PolicyHead::kGaussian).LayoutHash());
  }
  EXPECT_NE(PolicyNetwork(72, 2, 256, 0, PolicyHead::kDeterministic, kEnc).LayoutHash(),
            PolicyNetwork(87, 2, 256, 0, PolicyHead::kDeterministic, kEnc).LayoutHash());
  // Nor would the floats fit.
  PolicyNetwork enc(72, 2, 64, 0, PolicyHead::kDeterministic, kEnc);
  const std::vector<float> before = enc.FlatParameters();
  EXPECT_DEATH(enc.LoadFlatParameters(PolicyNetwork(72, 2, 64).FlatParameters()), "check failed");
  EXPECT_EQ(enc.FlatParameters(), before);
  EXPECT_STREQ(NetworkKindName(kEnc), "set_encoder");
  EXPECT_STREQ(NetworkKindName(NetworkKind::kMlp), "mlp");
  EXPECT_EQ(ParseNetworkKind("set_encoder"), kEnc);
  EXPECT_EQ(ParseNetworkKind("mlp"), NetworkKind::kMlp);
  EXPECT_EQ(ParseNetworkKind("transformer"), std::nullopt);
}

TEST(SetEncoderPolicyTest, FlatParametersRoundTripGivesIdenticalOutputs) {
  PolicyNetwork source(87, 2, 32, /*seed=*/1, PolicyHead::kDeterministic, kEnc);
  PolicyNetwork target(87, 2, 32, /*seed=*/2, PolicyHead::kDeterministic, kEnc);
  RandomiseStatistics(&source, 3);
  const std::vector<float> states = RandomEncoderStates(16, true, 4);
  EXPECT_NE(Act(source, states), Act(target, states));
  target.LoadFlatParameters(source.FlatParameters());
  EXPECT_EQ(target.FlatParameters(), source.FlatParameters());
  EXPECT_EQ(Act(target, states), Act(source, states));  // bit-exact
}

}  // namespace
}  // namespace dtd3::nn
