// SetEncoderForward (torch-free) against the LibTorch PolicyNetwork with
// NetworkKind::kSetEncoder, from the same flat parameter vector, on
// simulator states and on crafted edge rows.
#include "common/nn/set_encoder_forward.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "common/env/types.h"
#include "common/env/uav_env.h"
#include "common/nn/obs_normalizer.h"
#include "common/nn/policy.h"
#include "common/nn/policy_layout.h"
#include "common/nn/set_encoder_test_util.h"
#include "idl/config.pb.h"

namespace dtd3::nn {
namespace {

using testing::EncoderStateDim;
using testing::kSentinel;
using testing::RandomEncoderStates;

constexpr NetworkKind kEnc = NetworkKind::kSetEncoder;
constexpr int kAct = env::kActDim;
constexpr float kTol = 2e-5f;

// EGOCENTRIC states from the simulator (default env: 3 statics, 5 threats,
// sensor noise on), with episodes of fewer obstacles so that slots are
// empty, under random actions. With `fused`, the 15 perception values are
// appended as the pipeline lays them out: a present threat's future
// position near its current one and a confidence; an empty slot's sentinel
// and confidence 0.
std::vector<float> SimulatorStates(int rows, bool fused, uint32_t seed) {
  config::EnvConfig cfg;  // proto defaults: EGOCENTRIC
  env::UavEnv env(cfg);
  EXPECT_EQ(env.obs_dim(), env::kObsDimEgocentric);
  const int d = env::kObsDimEgocentric, dim = EncoderStateDim(fused);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  const int counts[][2] = {{3, 5}, {1, 2}, {0, 3}, {2, 0}, {3, 1}};
  std::vector<float> states;
  std::vector<float> obs(static_cast<size_t>(env.obs_dim()));
  int episode = 0;
  while (static_cast<int>(states.size()) < rows * dim) {
    const auto& c = counts[episode % 5];
    env.set_obstacle_counts(c[0], c[1]);
    env.Reset(seed * 1000u + static_cast<uint64_t>(episode), obs.data());
    ++episode;
    for (int step = 0; step < 25 && static_cast<int>(states.size()) < rows * dim; ++step) {
      // Every other step, to spread the rows over the episode.
      if (step % 2 == 0) {
        states.insert(states.end(), obs.begin(), obs.end());
        if (fused) {
          float* s = states.data() + states.size() - d;
          std::vector<float> extra(testing::kFusedExtra, 0.0f);
          for (int j = 0; j < env::kDynamicSlots; ++j) {
            const bool present = s[env::kObsEgoDynamic + env::kEgoDynamicStride * j + 2] > 0.0f;
            extra[2 * j] = present ? s[env::kObsDynamic + 2 * j] + 0.02f * normal(rng) : kSentinel;
            extra[2 * j + 1] = present ? s[env::kObsDynamic + 2 * j + 1] + 0.02f * normal(rng) : kSentinel;
            extra[2 * env::kDynamicSlots + j] = present ? 0.05f + 0.95f * unit(rng) : 0.0f;
          }
          states.insert(states.end(), extra.begin(), extra.end());
        }
      }
      const float action[kAct] = {2.0f * unit(rng) - 1.0f, 2.0f * unit(rng) - 1.0f};
      const env::StepResult result = env.Step(action, obs.data());
      if (result.terminated || result.truncated) break;
    }
  }
  return states;
}

// Rows the simulator rarely writes: no entity at all; threats head-on,
// receding, at rest relative to the UAV, passing sideways, at contact
// (proximity 1) and very far (1e-9); a slot with proximity 0 or < 0 but
// other values set (absent all the same); global values far outside the
// normalisation clip.
std::vector<float> EdgeStates(bool fused) {
  const int dim = EncoderStateDim(fused), d = env::kObsDimEgocentric;
  auto empty_row = [&] {
    std::vector<float> s(static_cast<size_t>(dim), 0.0f);
    for (int i = 0; i < env::kStaticSlots; ++i) s[env::kObsStatic + 2 * i] = s[env::kObsStatic + 2 * i + 1] = kSentinel;
    for (int j = 0; j < env::kDynamicSlots; ++j) {
      s[env::kObsDynamic + 2 * j] = s[env::kObsDynamic + 2 * j + 1] = kSentinel;
      if (fused) s[d + 2 * j] = s[d + 2 * j + 1] = kSentinel;
    }
    s[env::kObsHeading] = 1.0f;
    return s;
  };
  auto threat = [&](std::vector<float>& s, int j, float bx, float by, float proximity, float vx, float vy) {
    float* ego = s.data() + env::kObsEgoDynamic + env::kEgoDynamicStride * j;
    ego[0] = bx;
    ego[1] = by;
    ego[2] = proximity;
    ego[3] = vx;
    ego[4] = vy;
    s[env::kObsDynamic + 2 * j] = 0.1f * bx;
    s[env::kObsDynamic + 2 * j + 1] = 0.1f * by;
    if (fused) {
      s[d + 2 * j] = 0.1f * bx + 0.01f * vx;
      s[d + 2 * j + 1] = 0.1f * by + 0.01f * vy;
      s[d + 2 * env::kDynamicSlots + j] = 0.8f;
    }
  };
  auto obstacle = [&](std::vector<float>& s, int i, float bx, float by, float proximity) {
    float* ego = s.data() + env::kObsEgoStatic + env::kEgoStaticStride * i;
    ego[0] = bx;
    ego[1] = by;
    ego[2] = proximity;
    s[env::kObsStatic + 2 * i] = 0.2f * bx;
    s[env::kObsStatic + 2 * i + 1] = 0.2f * by;
    s[env::kObsStaticRadius + i] = 0.05f;
  };
  std::vector<float> out;
  auto add = [&](const std::vector<float>& s) { out.insert(out.end(), s.begin(), s.end()); };

  add(empty_row());  // nothing present
  {
    std::vector<float> s = empty_row();
    threat(s, 0, 1.0f, 0.0f, 0.5f, -1.0f, 0.0f);  // head-on, closing
    threat(s, 1, 0.0f, 1.0f, 0.3f, 0.0f, 0.8f);   // receding
    threat(s, 2, -0.6f, 0.8f, 0.9f, 0.0f, 0.0f);  // at rest relative to the UAV
    threat(s, 3, 0.8f, 0.6f, 0.2f, 0.0f, -1.0f);  // passing sideways
    threat(s, 4, 0.0f, -1.0f, 1.0f, 0.0f, 1.5f);  // contact, closing fast
    obstacle(s, 0, 1.0f, 0.0f, 0.7f);
    obstacle(s, 2, 0.0f, -1.0f, 1e-9f);  // far away, still present
    add(s);
  }
  {
    std::vector<float> s = empty_row();
    threat(s, 2, 0.6f, 0.8f, 1e-9f, -1.4f, -1.4f);  // far, closing (t_ca clamped to the horizon)
    threat(s, 4, 1.0f, 0.0f, 0.0f, -1.0f, 0.0f);    // proximity 0: absent despite the values
    threat(s, 0, 1.0f, 0.0f, -0.5f, -1.0f, 0.0f);   // negative proximity: absent
    obstacle(s, 1, 0.0f, 1.0f, 0.0f);               // absent despite the bearing
    obstacle(s, 0, -1.0f, 0.0f, 0.99f);
    for (int c = 0; c < env::kObsStatic; ++c) s[c] = (c % 2 ? 1e3f : -1e3f);  // far outside the clip
    s[env::kObsEgoVel] = 40.0f;
    s[env::kObsEgoGoalDir + 1] = -40.0f;
    add(s);
  }
  {
    std::vector<float> s = empty_row();
    for (int j = 0; j < env::kDynamicSlots; ++j) {
      const float a = 1.2566371f * static_cast<float>(j);
      threat(s, j, std::cos(a), std::sin(a), 0.1f + 0.2f * static_cast<float>(j), -std::cos(a) * 0.9f,
             0.3f * static_cast<float>(j) - 0.6f);
    }
    add(s);  // threats only
  }
  return out;
}

// Non-trivial statistics: mean N(0, 0.5), 1/std in [0.5, 2], and a few
// columns with 1/std 20 (so that the clip at +-kObsNormClip acts). For the
// Gaussian head, the log-std outputs' biases are pushed near the clamp
// bounds so that both clamps and the unclamped range are exercised, and the
// means' biases and weights scaled so that tanh is not near-linear.
std::vector<float> RandomisedFlat(PolicyNetwork* net, uint32_t seed) {
  std::vector<float> flat = net->FlatParameters();
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 0.5f);
  std::uniform_real_distribution<float> scale(0.5f, 2.0f);
  const int d = net->obs_dim();
  for (int i = 0; i < d; ++i) {
    flat[i] = normal(rng);
    flat[d + i] = (i % 7 == 3) ? 20.0f : scale(rng);
  }
  const int out = net->head() == PolicyHead::kGaussian ? 2 * kAct : kAct;
  const size_t bias = flat.size() - out, weight = bias - static_cast<size_t>(out) * net->hidden();
  for (size_t i = weight; i < bias; ++i) flat[i] *= 4.0f;
  if (net->head() == PolicyHead::kGaussian) {
    flat[bias + kAct] = 2.0f;       // log_std around the upper bound
    flat[bias + kAct + 1] = -5.0f;  // around the lower bound
  }
  net->LoadFlatParameters(flat);
  return flat;
}

float MaxAbsDiff(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  float m = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

TEST(SetEncoderForwardTest, ParameterCountIsThePolicyNetworks) {
  for (PolicyHead head : {PolicyHead::kDeterministic, PolicyHead::kGaussian}) {
    for (bool fused : {false, true}) {
      for (int hidden : {1, 32, 256}) {
        const int dim = EncoderStateDim(fused);
        const size_t n = SetEncoderForward::ParameterCount(dim, kAct, hidden, head);
        EXPECT_EQ(n, PolicyParameterCount(dim, kAct, hidden, head, kEnc)) << dim << " " << hidden;
        EXPECT_EQ(n, PolicyNetwork(dim, kAct, hidden, 0, head, kEnc).num_parameters()) << dim << " " << hidden;
        EXPECT_EQ(SetEncoderForward(dim, kAct, hidden, head).num_parameters(), n);
      }
    }
  }
  for (int dim : {29, 34, 71, 73, 86, 88})
    EXPECT_EQ(SetEncoderForward::ParameterCount(dim, kAct, 8, PolicyHead::kDeterministic), 0u) << dim;
  EXPECT_EQ(SetEncoderForward::ParameterCount(72, 0, 8, PolicyHead::kDeterministic), 0u);
  EXPECT_EQ(SetEncoderForward::ParameterCount(72, kAct, 0, PolicyHead::kDeterministic), 0u);
  EXPECT_EQ(SetEncoderForward::ParameterCount(72, kAct, 8, static_cast<PolicyHead>(7)), 0u);
}

struct Case {
  bool fused;
  PolicyHead head;
  int hidden;
};

std::string CaseName(const Case& c) {
  return std::string(c.fused ? "Fused87" : "Ego72") + (c.head == PolicyHead::kGaussian ? "Gaussian" : "Deterministic") +
         "Hidden" + std::to_string(c.hidden);
}
void PrintTo(const Case& c, std::ostream* os) { *os << CaseName(c); }

class SetEncoderForwardMatchTest : public ::testing::TestWithParam<Case> {};

TEST_P(SetEncoderForwardMatchTest, ForwardAndSampleMatchThePolicyNetwork) {
  const Case c = GetParam();
  const int dim = EncoderStateDim(c.fused);
  PolicyNetwork net(dim, kAct, c.hidden, /*seed=*/11 + c.hidden, c.head, kEnc);
  const std::vector<float> flat = RandomisedFlat(&net, 5 + dim);
  SetEncoderForward fast(dim, kAct, c.hidden, c.head);
  fast.Load(flat);

  // 134 rows: blocks of 64, 64 and 6 at the largest batch.
  std::vector<float> states = SimulatorStates(100, c.fused, 3);
  const std::vector<float> random = RandomEncoderStates(30, c.fused, 17);  // row 0 empty, row 1 full
  const std::vector<float> edge = EdgeStates(c.fused);
  states.insert(states.end(), edge.begin(), edge.end());
  states.insert(states.end(), random.begin(), random.end());
  const int total = static_cast<int>(states.size()) / dim;
  ASSERT_GE(total, 130);
  // The simulator rows have empty and present slots of both kinds.
  int present = 0, absent = 0;
  for (int r = 0; r < 100; ++r) {
    for (int j = 0; j < env::kDynamicSlots; ++j) {
      (states[static_cast<size_t>(r) * dim + env::kObsEgoDynamic + env::kEgoDynamicStride * j + 2] > 0 ? present
                                                                                                       : absent)++;
    }
  }
  EXPECT_GT(present, 50);
  EXPECT_GT(absent, 50);

  std::mt19937 rng(23);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<float> normals(static_cast<size_t>(total) * kAct);
  for (float& e : normals) e = normal(rng);
  normals[0] = 4.0f;
  normals[1] = -4.0f;

  for (int batch : {1, 16, 64, total}) {
    SCOPED_TRACE("batch " + std::to_string(batch));
    const size_t n = static_cast<size_t>(batch) * kAct;
    std::vector<float> want(n), got(n, 9.0f);
    net.Forward(states.data(), batch, want.data());
    fast.Forward(states.data(), batch, got.data());
    const float forward_diff = MaxAbsDiff(want, got);
    EXPECT_LE(forward_diff, kTol);
    // Also from an offset (the edge rows and the random rows at the front).
    const int tail = std::min(batch, total - 100);
    std::vector<float> want_tail(static_cast<size_t>(tail) * kAct), got_tail(want_tail.size());
    net.Forward(states.data() + static_cast<size_t>(100) * dim, tail, want_tail.data());
    fast.Forward(states.data() + static_cast<size_t>(100) * dim, tail, got_tail.data());
    EXPECT_LE(MaxAbsDiff(want_tail, got_tail), kTol);
    if (c.head == PolicyHead::kGaussian) {
      net.Sample(states.data(), batch, normals.data(), want.data());
      fast.Sample(states.data(), batch, normals.data(), got.data());
      const float sample_diff = MaxAbsDiff(want, got);
      EXPECT_LE(sample_diff, kTol);
      std::printf("dim %d gaussian hidden %d batch %d: max |diff| forward %.3g sample %.3g\n", dim, c.hidden, batch,
                  forward_diff, sample_diff);
    } else {
      std::printf("dim %d deterministic hidden %d batch %d: max |diff| forward %.3g\n", dim, c.hidden, batch,
                  forward_diff);
    }
  }
  // The actions are not all saturated or all alike (the comparison means something).
  std::vector<float> a(static_cast<size_t>(total) * kAct);
  fast.Forward(states.data(), total, a.data());
  const auto [lo, hi] = std::minmax_element(a.begin(), a.end());
  EXPECT_LT(*lo, -0.05f);
  EXPECT_GT(*hi, 0.05f);
  EXPECT_GT(std::count_if(a.begin(), a.end(), [](float v) { return std::abs(v) < 0.99f; }), total / 2);

  // New weights replace the old ones.
  PolicyNetwork other(dim, kAct, c.hidden, /*seed=*/99, c.head, kEnc);
  const std::vector<float> flat2 = RandomisedFlat(&other, 77);
  fast.Load(flat2.data(), flat2.size());
  std::vector<float> want(static_cast<size_t>(total) * kAct), got(want.size());
  other.Forward(states.data(), total, want.data());
  fast.Forward(states.data(), total, got.data());
  EXPECT_LE(MaxAbsDiff(want, got), kTol);
}

INSTANTIATE_TEST_SUITE_P(
    All, SetEncoderForwardMatchTest,
    ::testing::Values(Case{false, PolicyHead::kDeterministic, 32}, Case{false, PolicyHead::kDeterministic, 256},
                      Case{false, PolicyHead::kGaussian, 32}, Case{false, PolicyHead::kGaussian, 256},
                      Case{true, PolicyHead::kDeterministic, 32}, Case{true, PolicyHead::kDeterministic, 256},
                      Case{true, PolicyHead::kGaussian, 32}, Case{true, PolicyHead::kGaussian, 256}),
    [](const ::testing::TestParamInfo<Case>& info) { return CaseName(info.param); });

TEST(SetEncoderForwardTest, BatchZeroIsANoOp) {
  for (PolicyHead head : {PolicyHead::kDeterministic, PolicyHead::kGaussian}) {
    SetEncoderForward fast(72, kAct, 16, head);
    std::vector<float> out(kAct, 7.0f);
    fast.Forward(nullptr, 0, out.data());
    fast.Forward(nullptr, 0, nullptr);
    if (head == PolicyHead::kGaussian) {
      fast.Sample(nullptr, 0, nullptr, out.data());
      fast.Sample(nullptr, 0, nullptr, nullptr);
    }
    EXPECT_EQ(out, std::vector<float>(kAct, 7.0f));
  }
}

TEST(SetEncoderForwardTest, UnloadedWeightsGiveZeroActions) {
  SetEncoderForward fast(87, kAct, 16, PolicyHead::kGaussian);
  const std::vector<float> states = RandomEncoderStates(5, true, 1);
  std::vector<float> out(5 * kAct, 7.0f);
  fast.Forward(states.data(), 5, out.data());
  EXPECT_EQ(out, std::vector<float>(5 * kAct, 0.0f));
}

TEST(SetEncoderForwardDeathTest, RejectsBadArguments) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  PolicyNetwork net(72, kAct, 16, 0, PolicyHead::kDeterministic, kEnc);
  const std::vector<float> flat = net.FlatParameters();
  SetEncoderForward fast(72, kAct, 16, PolicyHead::kDeterministic);
  EXPECT_DEATH(fast.Load(flat.data(), flat.size() - 1), "flat parameter vector has");
  EXPECT_DEATH(fast.Load(flat.data(), flat.size() + 1), "the policy needs");
  // Weights of the fused policy do not load into the 72-value one.
  const std::vector<float> fused = PolicyNetwork(87, kAct, 16, 0, PolicyHead::kDeterministic, kEnc).FlatParameters();
  EXPECT_DEATH(fast.Load(fused), "flat parameter vector has");
  fast.Load(flat);
  std::vector<float> out(kAct);
  EXPECT_DEATH(fast.Forward(nullptr, -1, out.data()), "must be >= 0");
  EXPECT_DEATH(fast.Sample(nullptr, 1, nullptr, out.data()), "needs the Gaussian head");
  EXPECT_DEATH(SetEncoderForward(71, kAct, 16), "not a set-encoder policy");
  EXPECT_DEATH(SetEncoderForward(72, kAct, 0), "not a set-encoder policy");
}

// Microseconds per call, median of 5 runs of `iters` calls.
template <typename F>
double MicrosPerCall(int iters, F&& f) {
  for (int i = 0; i < 20; ++i) f();
  std::vector<double> runs;
  for (int run = 0; run < 5; ++run) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < iters; ++i) f();
    const auto t1 = std::chrono::steady_clock::now();
    runs.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / iters);
  }
  std::sort(runs.begin(), runs.end());
  return runs[2];
}

// Not asserted (a shared machine): the time per Forward of both, one thread.
TEST(SetEncoderForwardTest, TimeAgainstLibTorch) {
  SetTorchThreads(1);
  for (bool fused : {false, true}) {
    const int dim = EncoderStateDim(fused), hidden = 256;
    PolicyNetwork net(dim, kAct, hidden, 1, PolicyHead::kDeterministic, kEnc);
    SetEncoderForward fast(dim, kAct, hidden, PolicyHead::kDeterministic);
    fast.Load(RandomisedFlat(&net, 2));
    const std::vector<float> states = SimulatorStates(64, fused, 9);
    std::vector<float> out(64 * kAct);
    for (int batch : {16, 64}) {
      const double torch_us = MicrosPerCall(200, [&] { net.Forward(states.data(), batch, out.data()); });
      const double fast_us = MicrosPerCall(200, [&] { fast.Forward(states.data(), batch, out.data()); });
      std::printf("state_dim %d hidden %d batch %d: LibTorch %.1f us, SetEncoderForward %.1f us per Forward\n", dim,
                  hidden, batch, torch_us, fast_us);
      const std::string key = "d" + std::to_string(dim) + "_b" + std::to_string(batch);
      RecordProperty("torch_us_" + key, std::to_string(torch_us));
      RecordProperty("fast_us_" + key, std::to_string(fast_us));
    }
  }
}

}  // namespace
}  // namespace dtd3::nn
