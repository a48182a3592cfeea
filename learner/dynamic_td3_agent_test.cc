#include "learner/dynamic_td3_agent.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/nn/policy.h"
#include "idl/config.pb.h"
#include "learner/agent.h"
#include "learner/agent_factory.h"
#include "learner/checkpoint.h"
#include "learner/lagrange.h"
#include "learner/td3_agent.h"
#include "learner/test_util.h"

namespace dtd3::learner {
namespace {

using testing::ScopedTestDir;

using testing::OwnedBatch;
using testing::RandomBatch;
using testing::MetricValue;
using testing::SmallConfig;

config::AgentConfig DynamicConfig(int hidden = 32, uint64_t seed = 1) {
  config::AgentConfig c = SmallConfig(hidden, seed);
  c.set_kind(config::AgentConfig::DYNAMIC_TD3);
  return c;
}

// A fixed lambda: dual ascent with step 0 from lambda_init.
config::AgentConfig FixedLambda(double lambda, int hidden = 32, uint64_t seed = 1) {
  config::AgentConfig c = DynamicConfig(hidden, seed);
  c.mutable_lagrange()->set_mode(config::LagrangeConfig::DUAL);
  c.mutable_lagrange()->set_lr(0.0);
  c.mutable_lagrange()->set_lambda_init(lambda);
  return c;
}

OwnedBatch WithCosts(OwnedBatch b, uint32_t seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution costly(0.3);
  for (float& c : b.cost) c = costly(rng) ? 1.0f : 0.0f;
  return b;
}

// ------------------------------------------------------------------ targets

// obs 1, act 1, hidden 2. The target actor outputs tanh(0.5) for every
// state; each target critic's hidden layers pass (s, a) through unchanged
// (identity weights, s and a positive) and its last layer is a chosen
// linear map, so every target value can be computed by hand:
//   Q'task_1 = s + 2a + 0.1    Q'cost_1 = 0.5 s + a + 0.2
//   Q'task_2 = 2s + a - 0.3    Q'cost_2 = 0.2 s + 3a
TEST(DynamicTd3AgentTest, TargetsAreTaskMinAndCostMaxOverHandSetTwins) {
  config::AgentConfig c = DynamicConfig(/*hidden=*/2);
  c.set_target_noise(0.0);
  c.set_gamma(0.9);
  c.set_reward_scale(0.5);  // scales the reward
  c.set_cost_scale(0.25);   // and this the cost
  DynamicTd3Agent agent(c, 1, 1);
  //                         fc1.w        fc1.b      fc2.w        fc2.b   fc3.w           fc3.b
  agent.SetNetworkParameters("actor_target", {0, 0, 0.5f, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0});
  agent.SetNetworkParameters("critic1_target", {1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 2, 0.5f, 1, 0.1f, 0.2f});
  agent.SetNetworkParameters("critic2_target", {1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 2, 1, 0.2f, 3, -0.3f, 0});

  OwnedBatch b = RandomBatch(4, 1, 1, 1);
  b.next_obs = {0.5f, 1.0f, 3.0f, 3.0f};
  b.reward = {1.0f, -2.0f, 0.5f, 4.0f};
  b.cost = {0.0f, 1.0f, 2.0f, 1.0f};
  b.terminated = {0, 0, 0, 1};  // items 2 and 3: same s', truncated vs terminated
  const DynamicTd3Agent::Targets y = agent.ComputeTargets(b.view());

  const double a = std::tanh(0.5);
  auto task1 = [&](double s) { return s + 2 * a + 0.1; };
  auto task2 = [&](double s) { return 2 * s + a - 0.3; };
  auto cost1 = [&](double s) { return 0.5 * s + a + 0.2; };
  auto cost2 = [&](double s) { return 0.2 * s + 3 * a; };
  // The items pick different twins, so min/max cannot pass as "always Q1".
  ASSERT_LT(task2(0.5), task1(0.5));
  ASSERT_LT(task1(1.0), task2(1.0));
  ASSERT_GT(cost2(1.0), cost1(1.0));
  ASSERT_GT(cost1(3.0), cost2(3.0));
  for (int i = 0; i < 4; ++i) {
    const double s = b.next_obs[i], bootstrap = 0.9 * (1 - b.terminated[i]);
    const double task = 0.5 * b.reward[i] + bootstrap * std::min(task1(s), task2(s));
    const double cost = 0.25 * b.cost[i] + bootstrap * std::max(cost1(s), cost2(s));
    EXPECT_NEAR(y.task[i], task, 1e-6) << i;
    EXPECT_NEAR(y.cost[i], cost, 1e-6) << i;
  }
  // Terminated: no bootstrap at all.
  EXPECT_FLOAT_EQ(y.task[3], 2.0f);
  EXPECT_FLOAT_EQ(y.cost[3], 0.25f);
  EXPECT_GT(y.task[2], y.task[3] + 1);  // the truncated twin of item 3 bootstraps
}

TEST(DynamicTd3AgentTest, NStepTargetsBootstrapBothHeadsWithGammaToTheN) {
  config::AgentConfig one = DynamicConfig(32, 4);
  config::AgentConfig three = one;
  three.set_n_step(3);
  DynamicTd3Agent a(one, 5, 2), b(three, 5, 2);
  const OwnedBatch batch = WithCosts(RandomBatch(16, 5, 2, 8), 1);
  const auto y1 = a.ComputeTargets(batch.view()), y3 = b.ComputeTargets(batch.view());
  const double g2 = one.gamma() * one.gamma();
  for (int i = 0; i < batch.size; ++i) {
    EXPECT_NEAR(y3.task[i] - batch.reward[i], g2 * (y1.task[i] - batch.reward[i]), 1e-5) << i;
    EXPECT_NEAR(y3.cost[i] - batch.cost[i], g2 * (y1.cost[i] - batch.cost[i]), 1e-5) << i;
  }
}

// ------------------------------------------------------------------ update

TEST(DynamicTd3AgentTest, StatsReportBothHeadsLossesPriorityAndMetrics) {
  config::AgentConfig c = FixedLambda(0.7);
  c.set_target_noise(0.0);
  DynamicTd3Agent probe(c, 5, 2), agent(c, 5, 2);  // same seed: identical networks
  const int n = 32;
  OwnedBatch b = WithCosts(RandomBatch(n, 5, 2, 4), 2);
  for (int i = 0; i < n; ++i) b.is_weights[i] = 0.25f + 0.05f * static_cast<float>(i % 7);
  const auto y = probe.ComputeTargets(b.view());
  std::vector<float> t1(n), t2(n), c1(n), c2(n);
  probe.QValues(b.obs.data(), b.act.data(), n, t1.data(), t2.data(), c1.data(), c2.data());

  const UpdateStats stats = agent.Update(b.view());
  double task_loss = 0, cost_loss = 0, mean_q = 0, mean_q_cost = 0;
  ASSERT_EQ(stats.td_errors.size(), size_t{n});
  for (int i = 0; i < n; ++i) {
    const double w = b.is_weights[i];
    const double dt1 = t1[i] - y.task[i], dt2 = t2[i] - y.task[i], dc1 = c1[i] - y.cost[i], dc2 = c2[i] - y.cost[i];
    task_loss += w * (dt1 * dt1 + dt2 * dt2) / n;
    cost_loss += w * (dc1 * dc1 + dc2 * dc2) / n;
    mean_q += t1[i] / n;
    mean_q_cost += c1[i] / n;
    const double priority = 0.5 * (std::abs(dt1) + std::abs(dt2)) + 0.5 * (std::abs(dc1) + std::abs(dc2));
    EXPECT_NEAR(stats.td_errors[i], priority, 1e-5) << i;
  }
  EXPECT_NEAR(stats.critic_loss, task_loss + cost_loss, 1e-4 * std::max(1.0, task_loss + cost_loss));
  EXPECT_NEAR(MetricValue(stats, "critic_loss_task"), task_loss, 1e-4 * std::max(1.0, task_loss));
  EXPECT_NEAR(MetricValue(stats, "critic_loss_cost"), cost_loss, 1e-4 * std::max(1.0, cost_loss));
  EXPECT_NEAR(stats.mean_q, mean_q, 1e-5);
  EXPECT_NEAR(MetricValue(stats, "mean_q_cost"), mean_q_cost, 1e-5);
  EXPECT_DOUBLE_EQ(MetricValue(stats, "lambda"), 0.7);
  EXPECT_DOUBLE_EQ(MetricValue(stats, "cost_limit"), 10.0);
  EXPECT_DOUBLE_EQ(MetricValue(stats, "lagrange_cost"), 0.0);
  EXPECT_TRUE(stats.actor_updated);
}

// The first update steps the critics, then the actor against the stepped
// critic 1: its loss is -mean(Qtask_1 - lambda Qcost_1) / (1 + lambda) at the
// old policy's actions (which the stepped critics reproduce), and without
// the normalisation -mean(Qtask_1 - lambda Qcost_1).
TEST(DynamicTd3AgentTest, ActorLossIsTaskValueMinusLambdaTimesCostValueOverOnePlusLambda) {
  const int n = 32;
  const OwnedBatch b = WithCosts(RandomBatch(n, 5, 2, 5), 3);
  for (bool normalize : {true, false}) {
    for (double lambda : {0.0, 2.5, 9.0}) {
      config::AgentConfig c = FixedLambda(lambda);
      c.mutable_lagrange()->set_normalize_actor_loss(normalize);
      DynamicTd3Agent agent(c, 5, 2);
      std::vector<float> pi(n * 2);
      agent.Act(b.obs.data(), n, pi.data());
      const UpdateStats stats = agent.Update(b.view());
      std::vector<float> t1(n), t2(n), c1(n), c2(n);
      agent.QValues(b.obs.data(), pi.data(), n, t1.data(), t2.data(), c1.data(), c2.data());
      double expected = 0;
      for (int i = 0; i < n; ++i) expected -= (t1[i] - lambda * c1[i]) / n;
      if (normalize) expected /= 1.0 + lambda;
      EXPECT_NEAR(stats.actor_loss, expected, 1e-5) << "lambda " << lambda << " normalize " << normalize;
    }
  }
}

// lambda enters the actor's loss only: the same seed and batches with
// lambda 0 and 1 give the same critics and different actors. (The cost
// targets do reach the task head through the shared trunk, so "the cost
// head cannot move the actor at lambda 0" would not hold; docs/AGENTS.md.)
TEST(DynamicTd3AgentTest, LambdaMovesTheActorAndNotTheCriticsOfAnUpdate) {
  const OwnedBatch b = WithCosts(RandomBatch(16, 5, 2, 6), 4);
  struct After {
    std::vector<float> actor, q;
  };
  auto after_one_update = [&](double lambda) {
    DynamicTd3Agent agent(FixedLambda(lambda), 5, 2);
    agent.Update(b.view());
    After a;
    agent.ActorParameters(&a.actor);
    a.q.resize(4 * 16);
    agent.QValues(b.obs.data(), b.act.data(), 16, &a.q[0], &a.q[16], &a.q[32], &a.q[48]);
    return a;
  };
  const After zero = after_one_update(0.0), one = after_one_update(1.0);
  EXPECT_EQ(zero.q, one.q);
  EXPECT_NE(zero.actor, one.actor);
}

TEST(DynamicTd3AgentTest, EpisodeReportsDriveLambda) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  config::AgentConfig c = DynamicConfig();
  c.mutable_lagrange()->set_cost_limit(2.0);
  DynamicTd3Agent agent(c, 5, 2);
  const OwnedBatch b = WithCosts(RandomBatch(16, 5, 2, 7), 5);
  EXPECT_EQ(MetricValue(agent.Update(b.view()), "lambda"), 0.0);
  EpisodeReport costly;
  costly.cost = 12;
  for (int i = 0; i < 30; ++i) agent.OnEpisode(costly);
  const UpdateStats stats = agent.Update(b.view());
  EXPECT_GT(MetricValue(stats, "lambda"), 0.2);  // defaults: I 0.3 + kp P 0.1
  EXPECT_DOUBLE_EQ(MetricValue(stats, "lagrange_cost"), 12.0);
  EXPECT_DOUBLE_EQ(MetricValue(stats, "cost_limit"), 2.0);
  EpisodeReport bad;
  bad.cost = -1;
  EXPECT_DEATH(agent.OnEpisode(bad), "check failed");
}

// With the default PID multiplier: lambda climbs while the measured episode
// cost stays above the limit and comes back to 0 once it is met.
TEST(DynamicTd3AgentTest, LambdaRisesWhileTheCostIsAboveTheLimitAndFallsBackOnceItIsMet) {
  config::AgentConfig c = DynamicConfig();
  c.mutable_lagrange()->set_cost_limit(3.0);
  DynamicTd3Agent agent(c, 5, 2);
  EpisodeReport e;
  e.cost = 6.0;
  double previous = agent.lagrange().lambda();
  EXPECT_EQ(previous, 0.0);
  for (int i = 0; i < 400; ++i) {
    agent.OnEpisode(e);
    if (i % 50 == 49) {
      EXPECT_GT(agent.lagrange().lambda(), previous) << "episode " << i;
      previous = agent.lagrange().lambda();
    }
  }
  const double peak = agent.lagrange().lambda();
  EXPECT_GT(peak, 1.0);  // ki 0.001 x 3 x 400 = 1.2 of integral, plus kp's 0.03
  e.cost = 1.0;
  int back_at_zero = -1;
  for (int i = 0; i < 2000 && back_at_zero < 0; ++i) {
    agent.OnEpisode(e);
    if (agent.lagrange().lambda() == 0.0) back_at_zero = i;
  }
  EXPECT_GT(back_at_zero, 0) << "lambda still " << agent.lagrange().lambda();
  EXPECT_LT(back_at_zero, 1000);  // the integral falls 0.002 per episode
}

TEST(DynamicTd3AgentTest, RejectsBatchesWithoutCostsAndBadLagrangeSettings) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  DynamicTd3Agent agent(DynamicConfig(), 5, 2);
  const OwnedBatch b = RandomBatch(4, 5, 2, 9);
  Batch view = b.view();
  view.cost = nullptr;
  EXPECT_DEATH(agent.Update(view), "check failed");
  EXPECT_NO_THROW(agent.Update(b.view(/*with_weights=*/false)));
  config::AgentConfig c = DynamicConfig();
  c.mutable_lagrange()->set_window_episodes(0);
  EXPECT_DEATH(DynamicTd3Agent bad(c, 5, 2), "agent.lagrange.window_episodes \\(0\\)");
}

TEST(DynamicTd3AgentTest, ActorParametersLoadBitExactlyIntoPolicyNetwork) {
  DynamicTd3Agent agent(DynamicConfig(48), 7, 3);
  const OwnedBatch b = WithCosts(RandomBatch(32, 7, 3, 10), 6);
  for (int i = 0; i < 3; ++i) agent.Update(b.view());
  std::vector<float> flat;
  agent.ActorParameters(&flat);
  nn::PolicyNetwork policy(7, 3, 48);
  ASSERT_EQ(policy.LayoutHash(), agent.PolicyLayoutHash());
  policy.LoadFlatParameters(flat);
  const OwnedBatch probe = RandomBatch(20, 7, 3, 11);
  std::vector<float> from_policy(60), from_agent(60);
  policy.Forward(probe.obs.data(), 20, from_policy.data());
  agent.Act(probe.obs.data(), 20, from_agent.data());
  EXPECT_EQ(from_policy, from_agent);
}

// ------------------------------------------------------- constrained task

// A 2-D point flies from near (-1, 0) to the goal (1, 0): p' = clip(p +
// 0.2 a, -2, 2), reward -|p' - goal|, 20 steps per episode ending by time
// limit. Every step that ends inside the disc |p'| < 0.5 costs 1, and the
// straight (shortest) path crosses it: about 5 costly steps. Going around
// costs ~1.5 more steps of flight and no cost.
struct CostlyCrossing {
  static constexpr int kSteps = 20;
  static constexpr float kRadius = 0.5f;
  float x = 0, y = 0;
  int t = 0;
  void Reset(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(-0.1f, 0.1f), v(-0.25f, 0.25f);
    x = -1.0f + u(rng);
    y = v(rng);
    t = 0;
  }
  // Returns the reward; *cost gets the step's cost.
  float Step(const float* a, float* cost) {
    x = std::clamp(x + 0.2f * a[0], -2.0f, 2.0f);
    y = std::clamp(y + 0.2f * a[1], -2.0f, 2.0f);
    ++t;
    *cost = std::hypot(x, y) < kRadius ? 1.0f : 0.0f;
    return -std::hypot(x - 1.0f, y);
  }
  bool truncated() const { return t >= kSteps; }
};

struct CrossingResult {
  double eval_cost = 0;        // mean episode cost of the deterministic policy
  double eval_distance = 0;    // mean final distance to the goal
  double last_train_cost = 0;  // mean cost of the last 50 training episodes
};

CrossingResult EvaluateCrossing(const Agent& agent) {
  std::mt19937 rng(12345);
  CrossingResult r;
  const int episodes = 40;
  for (int e = 0; e < episodes; ++e) {
    CostlyCrossing env;
    env.Reset(rng);
    while (!env.truncated()) {
      float obs[2] = {env.x, env.y}, a[2], cost;
      agent.Act(obs, 1, a);
      env.Step(a, &cost);
      r.eval_cost += cost / episodes;
    }
    r.eval_distance += std::hypot(env.x - 1.0f, env.y) / episodes;
  }
  return r;
}

// Trains `agent` online with exploration noise, reporting every finished
// episode to it, as the distributed learner does.
CrossingResult TrainOnCrossing(Agent* agent) {
  std::mt19937 rng(7);
  std::normal_distribution<float> explore(0.0f, 0.2f);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  struct Transition {
    float s[2], a[2], r, c, s2[2];
  };
  std::vector<Transition> replay;
  std::vector<double> episode_costs;
  CostlyCrossing env;
  env.Reset(rng);
  double episode_cost = 0, episode_return = 0;
  const int kWarmup = 500, kSteps = 5000, kBatch = 64;
  OwnedBatch batch = RandomBatch(kBatch, 2, 2, 0);
  for (int step = 0; step < kSteps; ++step) {
    Transition tr{{env.x, env.y}, {0, 0}, 0, 0, {0, 0}};
    if (step < kWarmup) {
      tr.a[0] = uniform(rng);
      tr.a[1] = uniform(rng);
    } else {
      agent->Act(tr.s, 1, tr.a);
      for (float& a : tr.a) a = std::clamp(a + explore(rng), -1.0f, 1.0f);
    }
    tr.r = env.Step(tr.a, &tr.c);
    tr.s2[0] = env.x;
    tr.s2[1] = env.y;
    replay.push_back(tr);
    episode_cost += tr.c;
    episode_return += tr.r;
    if (env.truncated()) {
      EpisodeReport report;
      report.cost = episode_cost;
      report.ret = episode_return;
      report.length = CostlyCrossing::kSteps;
      agent->OnEpisode(report);
      episode_costs.push_back(episode_cost);
      episode_cost = episode_return = 0;
      env.Reset(rng);
    }
    if (step < kWarmup) continue;
    std::uniform_int_distribution<size_t> pick(0, replay.size() - 1);
    for (int i = 0; i < kBatch; ++i) {
      const Transition& t = replay[pick(rng)];
      std::copy(t.s, t.s + 2, &batch.obs[2 * i]);
      std::copy(t.a, t.a + 2, &batch.act[2 * i]);
      std::copy(t.s2, t.s2 + 2, &batch.next_obs[2 * i]);
      batch.reward[i] = t.r;
      batch.cost[i] = t.c;
    }
    agent->Update(batch.view());
  }
  CrossingResult r = EvaluateCrossing(*agent);
  const size_t tail = std::min<size_t>(50, episode_costs.size());
  for (size_t i = episode_costs.size() - tail; i < episode_costs.size(); ++i)
    r.last_train_cost += episode_costs[i] / tail;
  return r;
}

config::AgentConfig CrossingConfig(config::AgentConfig::Kind kind, uint64_t seed = 3) {
  config::AgentConfig c = SmallConfig(/*hidden=*/64, seed);
  c.set_kind(kind);
  c.set_actor_lr(1e-3);
  c.set_critic_lr(1e-3);
  c.set_gamma(0.9);
  config::LagrangeConfig* l = c.mutable_lagrange();
  l->set_mode(config::LagrangeConfig::PID);
  l->set_cost_limit(1.0);
  l->set_window_episodes(10);
  // Faster than the defaults: a 20-step episode and a policy that changes
  // within a few hundred updates.
  l->set_kp(0.05);
  l->set_ki(0.01);
  l->set_kd(0.05);
  l->set_ema_decay(0.9);
  l->set_d_delay(10);
  return c;
}

// Measured (5000 env steps, 4500 updates each, ~7 s of CPU for both; PID
// multiplier, limit 1): td3 flies straight through the disc, episode cost
// 4.95 for the deterministic policy and 5.38 over the last 50 training
// episodes (with exploration noise); dynamic_td3 goes around: 0.08 and
// 1.02, lambda 0.249, final distance 0.215 (td3 0.012).
// Other seeds (4, 5, 6) gave dynamic_td3 eval costs 0.05-0.08 and training
// costs 0.96-1.16 (DUAL: 0.03-0.38 and 0.86-1.44) against td3's 4.88-4.98
// and 5.36-5.40, but in some runs the constrained policy stalls at the
// disc's edge (final distance ~1.0) instead of going around: a local
// optimum of the deterministic actor, so only cost is asserted across the
// board and goal-reaching only for this seed.
TEST(DynamicTd3AgentTest, KeepsTheEpisodeCostNearTheLimitWhereTd3DoesNot) {
  Td3Agent td3(CrossingConfig(config::AgentConfig::TD3), 2, 2);
  DynamicTd3Agent dynamic(CrossingConfig(config::AgentConfig::DYNAMIC_TD3), 2, 2);
  const CrossingResult plain = TrainOnCrossing(&td3), safe = TrainOnCrossing(&dynamic);
  std::printf(
      "episode cost (eval / last 50 training): td3 %.2f / %.2f, dynamic_td3 %.2f / %.2f (limit 1), "
      "lambda %.3f; final distance td3 %.3f dynamic_td3 %.3f\n",
      plain.eval_cost, plain.last_train_cost, safe.eval_cost, safe.last_train_cost, dynamic.lagrange().lambda(),
      plain.eval_distance, safe.eval_distance);
  EXPECT_GT(plain.eval_cost, 3.0);
  EXPECT_GT(plain.last_train_cost, 3.0);
  EXPECT_LE(safe.eval_cost, 1.5);
  EXPECT_LE(safe.last_train_cost, 2.0);  // near the limit 1, not far below it either:
  EXPECT_GE(safe.last_train_cost, 0.3);  // the multiplier does not over-constrain
  EXPECT_LT(safe.eval_distance, 0.4);    // it still reaches the goal
  EXPECT_LT(plain.eval_distance, 0.3);
}

// ---------------------------------------------------------------- checkpoint

TEST(DynamicTd3AgentTest, CheckpointResumesBitIdenticallyIncludingLambda) {
  const ScopedTestDir scratch("dtd3_dyn_");
  const std::string dir = scratch.path() + "/ckpt";
  config::AgentConfig c = DynamicConfig(32, 1);
  c.set_obs_norm(true);
  c.mutable_lagrange()->set_cost_limit(3.0);
  c.mutable_lagrange()->set_window_episodes(4);
  c.mutable_lagrange()->set_d_delay(3);
  const OwnedBatch b = WithCosts(RandomBatch(32, 6, 2, 1), 7);
  DynamicTd3Agent saved(c, 6, 2);
  EpisodeReport e;
  for (int i = 0; i < 5; ++i) {
    saved.Update(b.view());
    e.cost = 2.0 * i + 1;
    saved.OnEpisode(e);
  }
  ASSERT_GT(saved.lagrange().lambda(), 0.0);
  ASSERT_TRUE(saved.Save(dir).ok());
  EXPECT_EQ(ReadManifest(dir)->kind, "DYNAMIC_TD3");

  config::AgentConfig other = c;
  other.set_seed(99);
  DynamicTd3Agent loaded(other, 6, 2);
  ASSERT_TRUE(loaded.Load(dir).ok());
  EXPECT_EQ(loaded.updates(), 5);
  EXPECT_EQ(loaded.lagrange().State(), saved.lagrange().State());
  for (int i = 0; i < 4; ++i) {
    e.cost = 7.0 - i;
    saved.OnEpisode(e);
    loaded.OnEpisode(e);
    const OwnedBatch next = WithCosts(RandomBatch(32, 6, 2, 10 + i), 20 + i);
    const UpdateStats x = saved.Update(next.view()), y = loaded.Update(next.view());
    EXPECT_EQ(x.critic_loss, y.critic_loss) << i;
    EXPECT_EQ(x.actor_loss, y.actor_loss) << i;
    EXPECT_EQ(x.td_errors, y.td_errors) << i;
    ASSERT_EQ(x.metrics.size(), y.metrics.size());
    for (int m = 0; m < x.metrics.size(); ++m) {
      EXPECT_STREQ(x.metrics.begin()[m].name, y.metrics.begin()[m].name);
      EXPECT_EQ(x.metrics.begin()[m].value, y.metrics.begin()[m].value) << x.metrics.begin()[m].name;
    }
    std::vector<float> pa, pb;
    saved.ActorParameters(&pa);
    loaded.ActorParameters(&pb);
    EXPECT_EQ(pa, pb) << i;
  }
  EXPECT_EQ(loaded.lagrange().State(), saved.lagrange().State());
  const auto ta = saved.ComputeTargets(b.view()), tb = loaded.ComputeTargets(b.view());
  EXPECT_EQ(ta.task, tb.task);
  EXPECT_EQ(ta.cost, tb.cost);

  // A TD3 checkpoint is not a Dynamic-TD3 one, and the Lagrange state must fit.
  ASSERT_TRUE(Td3Agent(SmallConfig(32), 6, 2).Save(dir + "_td3").ok());
  EXPECT_FALSE(loaded.Load(dir + "_td3").ok());
  config::AgentConfig wider_window = c;
  wider_window.mutable_lagrange()->set_window_episodes(5);
  DynamicTd3Agent mismatched(wider_window, 6, 2);
  {
    const util::Status st = mismatched.Load(dir);
    ASSERT_FALSE(st.ok()) << "loaded a window-4 multiplier into a window-5 one";
    EXPECT_NE(st.message().find("window_episodes"), std::string::npos) << st;
  }
}

// ---------------------------------------------------------------- factory

TEST(MakeAgentTest, BuildsDynamicTd3AndPlainTd3WithoutTheSafeDecision) {
  config::AgentConfig c = DynamicConfig();
  EXPECT_NE(dynamic_cast<DynamicTd3Agent*>(MakeAgent(c, 5, 2).get()), nullptr);
  c.set_safe_decision(false);
  std::unique_ptr<Agent> plain = MakeAgent(c, 5, 2);
  EXPECT_NE(dynamic_cast<Td3Agent*>(plain.get()), nullptr);
  const ScopedTestDir scratch("dtd3_dyn_");
  const std::string dir = scratch.path() + "/ckpt";
  ASSERT_TRUE(plain->Save(dir).ok());
  EXPECT_EQ(ReadManifest(dir)->kind, "TD3");  // it is TD3, and resumes as TD3
  EXPECT_TRUE(MakeAgent(SmallConfig(), 5, 2)->Load(dir).ok());
}

}  // namespace
}  // namespace dtd3::learner
