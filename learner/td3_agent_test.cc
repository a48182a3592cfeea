#include "learner/td3_agent.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "common/nn/policy.h"
#include "idl/config.pb.h"
#include "learner/agent.h"
#include "learner/agent_factory.h"
#include "learner/point_mass_test_util.h"
#include "learner/test_util.h"

namespace dtd3::learner {
namespace {

using testing::EvaluateFinalDistance;
using testing::MetricValue;
using testing::OwnedBatch;
using testing::TrainOnPointMass;
using testing::RandomBatch;
using testing::SmallConfig;

std::vector<float> Actions(const Agent& agent, const std::vector<float>& obs) {
  const int n = static_cast<int>(obs.size()) / agent.obs_dim();
  std::vector<float> a(n * agent.act_dim());
  agent.Act(obs.data(), n, a.data());
  return a;
}

// ---------------------------------------------------------------- learning

TEST(Td3AgentTest, LearnsToReachTheOriginOfAPointMass) {
  config::AgentConfig c = SmallConfig(/*hidden=*/64, /*seed=*/3);
  c.set_actor_lr(1e-3);  // faster than the paper's 1e-4 so the test is short
  c.set_critic_lr(1e-3);
  c.set_gamma(0.9);
  Td3Agent agent(c, 2, 2);
  const float initial_distance = EvaluateFinalDistance(agent);

  const int kWarmup = 500, kSteps = 5000;
  TrainOnPointMass(&agent, kSteps, kWarmup, /*noise=*/0.3f, /*seed=*/7);
  const float final_distance = EvaluateFinalDistance(agent);
  // Random starts are ~0.77 from the origin on average; an untrained policy
  // drifts; the trained one should hover close to the goal.
  EXPECT_GT(initial_distance, 0.3f);
  EXPECT_LT(final_distance, 0.05f) << "initial " << initial_distance;
  EXPECT_EQ(agent.updates(), kSteps - kWarmup);
}

// ------------------------------------------------------------------ target

TEST(Td3AgentTest, TerminatedTargetIsTheReward) {
  Td3Agent agent(SmallConfig(), 5, 2);
  OwnedBatch b = RandomBatch(16, 5, 2, 1);
  b.terminated.assign(16, 1.0f);
  const std::vector<float> y = agent.ComputeTargets(b.view());
  for (int i = 0; i < 16; ++i) EXPECT_EQ(y[i], b.reward[i]) << i;
}

// n-step targets: the same networks and target noise give
// y_n - r = gamma^(n-1) (y_1 - r): the bootstrap is discounted by gamma^n.
TEST(Td3AgentTest, NStepTargetsBootstrapWithGammaToTheN) {
  config::AgentConfig one = SmallConfig(32, /*seed=*/4);
  config::AgentConfig three = one;
  three.set_n_step(3);
  Td3Agent a(one, 5, 2), b(three, 5, 2);
  const OwnedBatch batch = RandomBatch(16, 5, 2, 8);
  const std::vector<float> y1 = a.ComputeTargets(batch.view()), y3 = b.ComputeTargets(batch.view());
  const double g2 = one.gamma() * one.gamma();
  for (int i = 0; i < batch.size; ++i) {
    EXPECT_NEAR(y3[i] - batch.reward[i], g2 * (y1[i] - batch.reward[i]), 1e-5) << i;
  }
}

// The agent, not the service, applies agent.reward_scale (to rewards only).
TEST(Td3AgentTest, RewardScaleMultipliesTheRewardInTheTarget) {
  config::AgentConfig c = SmallConfig();
  c.set_reward_scale(0.25);
  Td3Agent scaled(c, 5, 2), raw(SmallConfig(), 5, 2);  // same seed: same networks and noise
  OwnedBatch b = RandomBatch(16, 5, 2, 12);
  for (int i = 0; i < 16; i += 2) b.terminated[i] = 1.0f;
  const std::vector<float> ys = scaled.ComputeTargets(b.view()), yr = raw.ComputeTargets(b.view());
  for (int i = 0; i < 16; ++i) {
    EXPECT_NEAR(ys[i] - 0.25f * b.reward[i], yr[i] - b.reward[i], 1e-6) << i;
    if (b.terminated[i] != 0) {
      EXPECT_FLOAT_EQ(ys[i], 0.25f * b.reward[i]) << i;
    }
  }
}

TEST(Td3AgentTest, TargetIsClippedDoubleQOfTheTargetPolicy) {
  config::AgentConfig c = SmallConfig();
  c.set_target_noise(0.0);
  Td3Agent agent(c, 5, 2);  // fresh: target networks equal the online ones
  const int n = 64;
  OwnedBatch b = RandomBatch(n, 5, 2, 2);
  for (int i = 0; i < n; i += 2) b.terminated[i] = 1.0f;
  const std::vector<float> a2 = Actions(agent, b.next_obs);
  std::vector<float> q1(n), q2(n);
  agent.QValues(b.next_obs.data(), a2.data(), n, q1.data(), q2.data());
  const std::vector<float> y = agent.ComputeTargets(b.view());
  int min_is_q2 = 0;
  for (int i = 0; i < n; ++i) {
    const float expected = b.reward[i] + 0.99f * (1.0f - b.terminated[i]) * std::min(q1[i], q2[i]);
    EXPECT_NEAR(y[i], expected, 1e-5f) << i;
    min_is_q2 += q2[i] < q1[i];
  }
  // Both critics take the minimum somewhere, so the check above tells
  // min from "always Q1" or "always Q2".
  EXPECT_GT(min_is_q2, 0);
  EXPECT_LT(min_is_q2, n);
}

TEST(Td3AgentTest, TargetSmoothingNoiseIsClipped) {
  // Huge noise, clip 0.3: almost every draw is clipped to +-0.3, so each
  // target must be the clipped double-Q at clip(pi'(s') +- 0.3, -1, 1).
  config::AgentConfig c = SmallConfig();
  c.set_target_noise(10.0);
  c.set_target_noise_clip(0.3);
  Td3Agent agent(c, 4, 1);
  const int n = 256;
  OwnedBatch b = RandomBatch(n, 4, 1, 3);
  const std::vector<float> pi = Actions(agent, b.next_obs);
  std::vector<float> up(n), down(n), q1(n), q2(n), y_up(n), y_down(n);
  for (int i = 0; i < n; ++i) {
    up[i] = std::clamp(pi[i] + 0.3f, -1.0f, 1.0f);
    down[i] = std::clamp(pi[i] - 0.3f, -1.0f, 1.0f);
  }
  agent.QValues(b.next_obs.data(), up.data(), n, q1.data(), q2.data());
  for (int i = 0; i < n; ++i) y_up[i] = b.reward[i] + 0.99f * std::min(q1[i], q2[i]);
  agent.QValues(b.next_obs.data(), down.data(), n, q1.data(), q2.data());
  for (int i = 0; i < n; ++i) y_down[i] = b.reward[i] + 0.99f * std::min(q1[i], q2[i]);

  const std::vector<float> y = agent.ComputeTargets(b.view());
  int matched_up = 0, matched_down = 0;
  for (int i = 0; i < n; ++i) {
    if (std::abs(y_up[i] - y_down[i]) < 1e-4f) continue;  // ambiguous item
    matched_up += std::abs(y[i] - y_up[i]) < 1e-5f;
    matched_down += std::abs(y[i] - y_down[i]) < 1e-5f;
  }
  // P(|N(0, 10)| < 0.3) ~ 2.4%: expect ~48.8% each side.
  EXPECT_GT(matched_up + matched_down, 0.9 * n);
  EXPECT_GT(matched_up, 0.3 * n);
  EXPECT_GT(matched_down, 0.3 * n);
}

// ------------------------------------------------------------------ update

TEST(Td3AgentTest, StatsReportPreUpdateTdErrorsAndMeanQ) {
  config::AgentConfig c = SmallConfig();
  c.set_target_noise(0.0);
  Td3Agent probe(c, 5, 2), agent(c, 5, 2);  // same seed: identical networks
  const int n = 32;
  const OwnedBatch b = RandomBatch(n, 5, 2, 4);
  const std::vector<float> y = probe.ComputeTargets(b.view());
  std::vector<float> q1(n), q2(n);
  probe.QValues(b.obs.data(), b.act.data(), n, q1.data(), q2.data());

  const UpdateStats stats = agent.Update(b.view());
  ASSERT_EQ(stats.td_errors.size(), size_t{n});
  double mean_q = 0, loss = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(stats.td_errors[i], 0.5f * (std::abs(y[i] - q1[i]) + std::abs(y[i] - q2[i])), 1e-5f);
    mean_q += q1[i] / n;
    loss += ((q1[i] - y[i]) * (q1[i] - y[i]) + (q2[i] - y[i]) * (q2[i] - y[i])) / n;
  }
  EXPECT_NEAR(stats.mean_q, mean_q, 1e-5);
  EXPECT_NEAR(stats.critic_loss, loss, 1e-4 * std::max(1.0, loss));
  EXPECT_TRUE(stats.actor_updated);  // the first update steps the actor
}

TEST(Td3AgentTest, ActorAndTargetsMoveOnlyEveryPolicyDelayUpdates) {
  config::AgentConfig c = SmallConfig();
  c.set_policy_delay(3);
  c.set_target_noise(0.0);
  Td3Agent agent(c, 5, 2);
  const OwnedBatch b = RandomBatch(32, 5, 2, 5);
  std::vector<float> before, after;
  agent.ActorParameters(&before);
  std::vector<float> targets_before = agent.ComputeTargets(b.view());
  for (int i = 0; i < 9; ++i) {
    const UpdateStats stats = agent.Update(b.view());
    agent.ActorParameters(&after);
    const std::vector<float> targets_after = agent.ComputeTargets(b.view());
    const bool expect_actor = i % 3 == 0;
    EXPECT_EQ(stats.actor_updated, expect_actor) << "update " << i;
    EXPECT_EQ(after != before, expect_actor) << "update " << i;
    EXPECT_EQ(targets_after != targets_before, expect_actor) << "update " << i;
    before = after;
    targets_before = targets_after;
  }
  EXPECT_EQ(agent.updates(), 9);
}

// ---------------------------------------------------- behaviour cloning

// Mean squared distance between the policy's actions and a = (0.6, -0.4) s[0:2]
// after `updates` updates on one batch carrying those actions.
double CloningError(double bc_weight, int updates) {
  config::AgentConfig c = SmallConfig(/*hidden=*/64, /*seed=*/4);
  c.set_actor_lr(1e-3);
  c.set_policy_delay(1);
  c.set_bc_weight(bc_weight);
  Td3Agent agent(c, 5, 2);
  OwnedBatch b = RandomBatch(64, 5, 2, 11);
  for (int i = 0; i < b.size; ++i) {
    b.act[2 * i] = std::clamp(0.6f * b.obs[5 * i], -1.0f, 1.0f);
    b.act[2 * i + 1] = std::clamp(-0.4f * b.obs[5 * i + 1], -1.0f, 1.0f);
  }
  for (int i = 0; i < updates; ++i) agent.Update(b.view());
  const std::vector<float> a = Actions(agent, b.obs);
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += (a[i] - b.act[i]) * (a[i] - b.act[i]);
  return sum / b.size;
}

TEST(Td3AgentTest, BehaviourCloningPullsThePolicyToTheReplayActions) {
  const double plain = CloningError(0.0, 300);
  const double cloned = CloningError(10.0, 300);
  EXPECT_LT(cloned, 0.05) << "plain " << plain;
  EXPECT_GT(plain, 4 * cloned);
}

TEST(Td3AgentTest, BehaviourCloningWeightDecaysLinearlyToZero) {
  config::AgentConfig c = SmallConfig();
  c.set_policy_delay(1);
  c.set_bc_weight(2.0);
  c.set_bc_decay_updates(4);
  Td3Agent agent(c, 5, 2);
  const OwnedBatch b = RandomBatch(16, 5, 2, 12);
  const double expected[] = {2.0, 1.5, 1.0, 0.5, 0.0, 0.0};
  for (double w : expected) {
    const UpdateStats stats = agent.Update(b.view());
    const double* reported = stats.metrics.Find("bc_weight");
    ASSERT_NE(reported, nullptr);
    EXPECT_DOUBLE_EQ(*reported, w) << "update " << agent.updates();
  }
}

// ------------------------------------------------------ teacher guidance

// Teacher actions uniform in [-1, 1], every fourth row unlabelled (NaN).
OwnedBatch WithTeacher(OwnedBatch b, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  b.expert.resize(b.act.size());
  for (float& x : b.expert) x = uniform(rng);
  for (int i = 0; i < b.size; i += 4) {
    for (int k = 0; k < b.act_dim; ++k) b.expert[i * b.act_dim + k] = std::nanf("");
  }
  return b;
}

// The Q-filter imitates exactly the labelled items where Q1(s, a_e) >
// Q1(s, pi(s)). The learning rates are tiny, so the critic the actor step
// reads is the one measured before the update (to float rounding: one item
// may sit on the boundary).
TEST(Td3AgentTest, TeacherQFilterKeepsOnlyItemsWhereTheCriticPrefersTheTeachersAction) {
  for (bool q_filter : {true, false}) {
    config::AgentConfig c = SmallConfig(/*hidden=*/32, /*seed=*/3);
    c.set_policy_delay(1);
    c.set_actor_lr(1e-12);
    c.set_critic_lr(1e-12);
    c.set_teacher_bc_weight(1.0);
    c.set_teacher_q_filter(q_filter);
    Td3Agent agent(c, 5, 2);
    const int n = 64;
    const OwnedBatch b = WithTeacher(RandomBatch(n, 5, 2, 21), 22);
    const std::vector<float> pi = Actions(agent, b.obs);
    std::vector<float> e(b.expert);
    for (float& x : e) x = std::isnan(x) ? 0.0f : x;
    std::vector<float> q_pi(n), q_e(n), unused(n);
    agent.QValues(b.obs.data(), pi.data(), n, q_pi.data(), unused.data());
    agent.QValues(b.obs.data(), e.data(), n, q_e.data(), unused.data());
    int labelled = 0, preferred = 0;
    for (int i = 0; i < n; ++i) {
      if (std::isnan(b.expert[2 * i])) continue;
      ++labelled;
      preferred += q_e[i] > q_pi[i];
    }
    ASSERT_EQ(labelled, 48);
    ASSERT_GT(preferred, 4);  // the filter has something to keep and something to drop
    ASSERT_LT(preferred, 44);
    const UpdateStats stats = agent.Update(b.view());
    EXPECT_DOUBLE_EQ(MetricValue(stats, "teacher_labelled"), 48.0 / n);
    const double kept = MetricValue(stats, "teacher_kept") * n;
    EXPECT_NEAR(kept, q_filter ? preferred : labelled, q_filter ? 1.0 : 0.0) << "q_filter " << q_filter;
  }
}

// Mean squared distance of the policy to a teacher a_e = (0.6, -0.4) s[0:2]
// after 300 updates (no Q-filter: the term alone pulls).
double TeacherError(double weight) {
  config::AgentConfig c = SmallConfig(/*hidden=*/64, /*seed=*/4);
  c.set_actor_lr(1e-3);
  c.set_policy_delay(1);
  c.set_teacher_bc_weight(weight);
  c.set_teacher_q_filter(false);
  Td3Agent agent(c, 5, 2);
  OwnedBatch b = RandomBatch(64, 5, 2, 11);
  b.expert.resize(b.act.size());
  for (int i = 0; i < b.size; ++i) {
    b.expert[2 * i] = std::clamp(0.6f * b.obs[5 * i], -1.0f, 1.0f);
    b.expert[2 * i + 1] = std::clamp(-0.4f * b.obs[5 * i + 1], -1.0f, 1.0f);
  }
  for (int i = 0; i < 300; ++i) agent.Update(b.view());
  const std::vector<float> a = Actions(agent, b.obs);
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += (a[i] - b.expert[i]) * (a[i] - b.expert[i]);
  return sum / b.size;
}

TEST(Td3AgentTest, TeacherTermPullsThePolicyToTheTeachersActions) {
  const double plain = TeacherError(0.0), guided = TeacherError(10.0);
  EXPECT_LT(guided, 0.05) << "plain " << plain;
  EXPECT_GT(plain, 4 * guided);
}

// With teacher_bc_weight 0 a batch's teacher block changes nothing, bit for bit.
TEST(Td3AgentTest, WithGuidanceOffTheTeacherBlockChangesNothing) {
  config::AgentConfig c = SmallConfig(/*hidden=*/32, /*seed=*/5);
  c.set_policy_delay(1);
  c.set_teacher_bc_weight(0.0);  // guidance off (the default is on)
  Td3Agent with(c, 5, 2), without(c, 5, 2);
  const OwnedBatch plain = RandomBatch(32, 5, 2, 31);
  const OwnedBatch labelled = WithTeacher(plain, 32);
  for (int i = 0; i < 5; ++i) {
    with.Update(labelled.view());
    without.Update(plain.view());
  }
  std::vector<float> a, b;
  with.ActorParameters(&a);
  without.ActorParameters(&b);
  EXPECT_EQ(a, b);
  std::vector<float> q1a(32), q2a(32), q1b(32), q2b(32);
  with.QValues(plain.obs.data(), plain.act.data(), 32, q1a.data(), q2a.data());
  without.QValues(plain.obs.data(), plain.act.data(), 32, q1b.data(), q2b.data());
  EXPECT_EQ(q1a, q1b);
  EXPECT_EQ(q2a, q2b);
}

TEST(Td3AgentTest, ZeroImportanceWeightRemovesAnItem) {
  const int n = 8, last = n - 1;
  const OwnedBatch base = RandomBatch(n, 5, 2, 6);
  OwnedBatch changed = base;  // same states, different transition for `last`
  changed.reward[last] = 1000.0f;
  changed.act[2 * last] = -changed.act[2 * last];
  changed.next_obs[5 * last] += 3.0f;
  changed.terminated[last] = 1.0f;
  const OwnedBatch probe = RandomBatch(16, 5, 2, 7);

  auto train = [&](OwnedBatch b, float weight) {
    b.is_weights[last] = weight;
    auto agent = std::make_unique<Td3Agent>(SmallConfig(), 5, 2);
    for (int i = 0; i < 3; ++i) agent->Update(b.view());
    std::vector<float> params, q1(16), q2(16);
    agent->ActorParameters(&params);
    agent->QValues(probe.obs.data(), probe.act.data(), 16, q1.data(), q2.data());
    params.insert(params.end(), q1.begin(), q1.end());
    params.insert(params.end(), q2.begin(), q2.end());
    return params;
  };
  const std::vector<float> a = train(base, 0.0f), b = train(changed, 0.0f);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) ASSERT_FLOAT_EQ(a[i], b[i]) << i;
  // Control: with weight 1 the changed item does move the networks.
  EXPECT_NE(train(base, 1.0f), train(changed, 1.0f));
}

TEST(Td3AgentTest, SameSeedAndBatchesGiveTheSameRun) {
  const OwnedBatch b = RandomBatch(16, 5, 2, 8);
  auto run = [&](uint64_t seed) {
    Td3Agent agent(SmallConfig(32, seed), 5, 2);
    for (int i = 0; i < 4; ++i) agent.Update(b.view());
    std::vector<float> p;
    agent.ActorParameters(&p);
    return p;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

TEST(Td3AgentTest, RejectsMismatchedBatches) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  Td3Agent agent(SmallConfig(), 5, 2);
  OwnedBatch b = RandomBatch(4, 5, 2, 9);
  Batch view = b.view();
  view.obs_dim = 6;
  EXPECT_DEATH(agent.Update(view), "check failed");
  view = b.view();
  view.next_obs = nullptr;
  EXPECT_DEATH(agent.Update(view), "check failed");
  view = b.view();
  view.size = 0;
  EXPECT_DEATH(agent.Update(view), "check failed");
  EXPECT_NO_THROW(agent.Update(b.view(/*with_weights=*/false)));
}

// ------------------------------------------------------- policy transfer

TEST(Td3AgentTest, ActorParametersLoadBitExactlyIntoPolicyNetwork) {
  Td3Agent agent(SmallConfig(48), 7, 3);
  const OwnedBatch b = RandomBatch(32, 7, 3, 10);
  for (int i = 0; i < 3; ++i) agent.Update(b.view());
  std::vector<float> flat;
  agent.ActorParameters(&flat);
  nn::PolicyNetwork policy(7, 3, 48);
  ASSERT_EQ(policy.LayoutHash(), agent.PolicyLayoutHash());
  ASSERT_EQ(policy.num_parameters(), flat.size());
  policy.LoadFlatParameters(flat);
  EXPECT_EQ(policy.FlatParameters(), flat);
  const OwnedBatch probe = RandomBatch(20, 7, 3, 11);
  std::vector<float> from_policy(20 * 3);
  policy.Forward(probe.obs.data(), 20, from_policy.data());
  EXPECT_EQ(from_policy, Actions(agent, probe.obs));  // bit-exact
}

TEST(Td3AgentTest, PolicyLayoutHashDiffersForDifferentHiddenSizes) {
  EXPECT_NE(Td3Agent(SmallConfig(32), 5, 2).PolicyLayoutHash(), Td3Agent(SmallConfig(64), 5, 2).PolicyLayoutHash());
  EXPECT_EQ(Td3Agent(SmallConfig(32, 1), 5, 2).PolicyLayoutHash(),
            Td3Agent(SmallConfig(32, 2), 5, 2).PolicyLayoutHash());
}

// ---------------------------------------------------------------- factory

TEST(MakeAgentTest, BuildsTd3ForTd3Itd3AndTd3Ee) {
  config::AgentConfig c = SmallConfig();
  EXPECT_NE(dynamic_cast<Td3Agent*>(MakeAgent(c, 5, 2).get()), nullptr);
  c.set_kind(config::AgentConfig::ITD3);
  EXPECT_NE(dynamic_cast<Td3Agent*>(MakeAgent(c, 5, 2).get()), nullptr);
  c.set_kind(config::AgentConfig::TD3_EE);
  EXPECT_NE(dynamic_cast<Td3Agent*>(MakeAgent(c, 5, 2).get()), nullptr);
}

TEST(MakeAgentTest, BuildsEveryKindAndRejectsBadDimensions) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  config::AgentConfig c = SmallConfig();
  for (int k = config::AgentConfig::Kind_MIN; k <= config::AgentConfig::Kind_MAX; ++k) {
    if (!config::AgentConfig::Kind_IsValid(k)) continue;
    c.set_kind(static_cast<config::AgentConfig::Kind>(k));
    EXPECT_NE(MakeAgent(c, 5, 2), nullptr) << config::AgentConfig::Kind_Name(c.kind());
  }
  // A kind outside the enum cannot be set (protobuf asserts it) nor parsed
  // (config::Validate): MakeAgent's CHECK after its switch is unreachable.
  c.set_kind(config::AgentConfig::TD3);
  EXPECT_DEATH(MakeAgent(c, 0, 2), "check failed");
  c.set_policy_delay(0);
  EXPECT_DEATH(MakeAgent(c, 5, 2), "check failed");
}

}  // namespace
}  // namespace dtd3::learner
