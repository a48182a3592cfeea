#include "actor/rollout_worker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/env/uav_env.h"

namespace dtd3::actor {
namespace {

// Records every call so the tests can check batching.
class CountingPolicy : public policy::BatchPolicy {
 public:
  std::string name() const override { return "counting"; }
  int obs_dim() const override { return env::kObsDim; }
  int act_dim() const override { return env::kActDim; }
  void Act(const float* obs, int n, float* actions) override {
    ++calls;
    last_batch = n;
    for (int i = 0; i < n; ++i) {
      actions[2 * i] = 1.0f;  // full throttle, straight on
      actions[2 * i + 1] = 0.0f;
      (void)obs;
    }
  }
  int calls = 0;
  int last_batch = 0;
};

config::EnvConfig ShortEpisodes() {
  config::EnvConfig env;
  env.set_observation(config::EnvConfig::PAPER);  // the tests index rows of kObsDim
  env.set_max_steps(7);
  env.set_dynamic_obstacles(2);
  return env;
}

config::ActorConfig Actor(int k, int warmup) {
  config::ActorConfig a;
  a.set_num_envs(k);
  a.set_warmup_steps(warmup);
  a.set_batch_transitions(16);
  a.set_exploration_noise(0.0);
  return a;
}

TEST(RolloutWorkerTest, OneBatchedPolicyCallPerTick) {
  CountingPolicy policy;
  IdentityPipeline pipeline;
  RolloutWorker worker(ShortEpisodes(), Actor(5, 0), &policy, &pipeline);
  for (int t = 0; t < 10; ++t) worker.Tick();
  EXPECT_EQ(policy.calls, 10);
  EXPECT_EQ(policy.last_batch, 5);
  EXPECT_EQ(worker.env_steps(), 50);
  EXPECT_EQ(worker.pending(), 50);
}

TEST(RolloutWorkerTest, WarmupActsRandomlyWithoutThePolicy) {
  CountingPolicy policy;
  IdentityPipeline pipeline;
  RolloutWorker worker(ShortEpisodes(), Actor(4, 40), &policy, &pipeline);
  for (int t = 0; t < 10; ++t) worker.Tick();
  EXPECT_EQ(policy.calls, 0);
  std::vector<float> data;
  std::vector<uint8_t> flags;
  const int n = worker.TakeBatch(40, &data, &flags);
  ASSERT_EQ(n, 40);
  const dds::TransitionLayout l = worker.layout();
  double mean = 0;
  for (int j = 0; j < n * env::kActDim; ++j) {
    const float a = data[l.act(n) + j];
    EXPECT_GE(a, -1.0f);
    EXPECT_LE(a, 1.0f);
    mean += a;
  }
  EXPECT_LT(std::fabs(mean / (n * env::kActDim)), 0.25);  // uniform on [-1, 1]
  worker.Tick();
  EXPECT_EQ(policy.calls, 1);  // warm-up over
}

TEST(RolloutWorkerTest, BatchesAreTheEnvironmentsTransitionsInOrder) {
  CountingPolicy policy;
  IdentityPipeline pipeline;
  const config::EnvConfig env_cfg = ShortEpisodes();
  RolloutWorker worker(env_cfg, Actor(1, 0), &policy, &pipeline);
  // The same copy, stepped by hand with the same seed, gives the same data.
  env::VecEnv reference(env_cfg, 1, Actor(1, 0).seed());
  std::vector<float> obs(env::kObsDim), next(env::kObsDim), final_obs(env::kObsDim);
  reference.Reset(obs.data());
  const float action[2] = {1.0f, 0.0f};
  for (int t = 0; t < 10; ++t) worker.Tick();
  std::vector<float> data;
  std::vector<uint8_t> flags;
  const int n = worker.TakeBatch(10, &data, &flags);
  ASSERT_EQ(n, 10);
  const dds::TransitionLayout l = worker.layout();
  int episodes = 0;
  for (int j = 0; j < n; ++j) {
    env::StepResult r;
    env::EpisodeMetrics m;
    reference.Step(action, next.data(), final_obs.data(), &r, &m);
    const bool done = r.terminated || r.truncated;
    for (int d = 0; d < env::kObsDim; ++d) {
      ASSERT_EQ(data[l.obs(n) + j * env::kObsDim + d], obs[d]) << "transition " << j;
      // s' of the last step of an episode is the final observation, not the
      // first observation of the next episode.
      ASSERT_EQ(data[l.next_obs(n) + j * env::kObsDim + d], done ? final_obs[d] : next[d]) << "transition " << j;
    }
    EXPECT_EQ(data[l.reward(n) + j], r.reward);
    EXPECT_EQ(data[l.cost(n) + j], r.cost);
    EXPECT_EQ(flags[l.terminated(n) + j], r.terminated ? 1 : 0);
    EXPECT_EQ(flags[l.truncated(n) + j], r.truncated ? 1 : 0);
    episodes += done;
    obs = next;
  }
  EXPECT_GE(episodes, 1);  // max_steps 7: at least one episode ended in 10 steps
  EXPECT_EQ(static_cast<int>(worker.TakeEpisodes().size()), episodes);
  EXPECT_EQ(worker.pending(), 0);
}

// n-step records: the discounted reward and cost sums of the next n steps
// (fewer at an episode's end) with the state n steps on, compared with the
// same copy stepped by hand.
TEST(RolloutWorkerTest, NStepRecordsSumDiscountedRewardsUpToTheEpisodeEnd) {
  CountingPolicy policy;
  IdentityPipeline pipeline;
  const config::EnvConfig env_cfg = ShortEpisodes();  // 7 steps per episode
  const int n_step = 3;
  const double gamma = 0.9;
  RolloutWorker worker(env_cfg, Actor(1, 0), &policy, &pipeline, n_step, gamma);
  env::VecEnv reference(env_cfg, 1, Actor(1, 0).seed());
  const int steps = 7;
  std::vector<std::vector<float>> obs(steps + 1, std::vector<float>(env::kObsDim));
  std::vector<float> final_obs(env::kObsDim), scratch(env::kObsDim);
  std::vector<env::StepResult> results(steps);
  reference.Reset(obs[0].data());
  const float action[2] = {1.0f, 0.0f};
  env::EpisodeMetrics m;
  for (int t = 0; t < steps; ++t) reference.Step(action, obs[t + 1].data(), final_obs.data(), &results[t], &m);
  ASSERT_TRUE(results[steps - 1].terminated || results[steps - 1].truncated);
  obs[steps] = final_obs;  // s' of the last step is the final observation

  for (int t = 0; t < steps; ++t) worker.Tick();
  EXPECT_EQ(worker.pending(), steps);  // the episode's end flushed its window
  std::vector<float> data;
  std::vector<uint8_t> flags;
  const int n = worker.TakeBatch(steps, &data, &flags);
  ASSERT_EQ(n, steps);
  const dds::TransitionLayout l = worker.layout();
  for (int j = 0; j < n; ++j) {
    const int last = std::min(j + n_step, steps);
    double reward = 0, cost = 0, discount = 1;
    for (int t = j; t < last; ++t, discount *= gamma) {
      reward += discount * results[t].reward;
      cost += discount * results[t].cost;
    }
    EXPECT_FLOAT_EQ(data[l.reward(n) + j], static_cast<float>(reward)) << j;
    EXPECT_FLOAT_EQ(data[l.cost(n) + j], static_cast<float>(cost)) << j;
    for (int d = 0; d < env::kObsDim; ++d) {
      ASSERT_EQ(data[l.obs(n) + j * env::kObsDim + d], obs[j][d]) << j;
      ASSERT_EQ(data[l.next_obs(n) + j * env::kObsDim + d], obs[last][d]) << j;
    }
    const bool ends = last == steps;
    EXPECT_EQ(flags[l.terminated(n) + j], ends && results[steps - 1].terminated ? 1 : 0) << j;
    EXPECT_EQ(flags[l.truncated(n) + j], ends && results[steps - 1].truncated ? 1 : 0) << j;
  }
  // The records' n and gamma are part of the layout hash: a learner with
  // another n-step setting rejects them.
  EXPECT_EQ(l.n_step, n_step);
  EXPECT_NE(l.Hash(), (dds::TransitionLayout{l.obs_dim, l.act_dim, 1, gamma}.Hash()));
  EXPECT_NE(l.Hash(), (dds::TransitionLayout{l.obs_dim, l.act_dim, n_step, 0.99}.Hash()));
}

// Curriculum: the first episodes have no threats, later ones all of them.
TEST(RolloutWorkerTest, ThreatCurriculumAddsThreatsAsTheWorkerGoesOn) {
  CountingPolicy policy;
  IdentityPipeline pipeline;
  config::ActorConfig actor = Actor(4, 0);
  actor.set_threat_curriculum_steps(400);
  RolloutWorker worker(ShortEpisodes(), actor, &policy, &pipeline);
  // Tick 1 sets presence 0 before the first auto-resets (after 7 steps).
  worker.Tick();
  const int empty_slot_x = env::kObsDynamic;
  int threatless = 0, full = 0;
  for (int t = 1; t < 200; ++t) {
    worker.Tick();
    std::vector<float> data;
    std::vector<uint8_t> flags;
    const int n = worker.TakeBatch(worker.pending(), &data, &flags);
    const dds::TransitionLayout l = worker.layout();
    for (int j = 0; j < n; ++j) {
      const float x = data[l.obs(n) + j * env::kObsDim + empty_slot_x];
      const float x2 = data[l.obs(n) + j * env::kObsDim + empty_slot_x + 2];
      const bool none = x == ShortEpisodes().sentinel();
      const bool both = x != ShortEpisodes().sentinel() && x2 != ShortEpisodes().sentinel();
      if (t > 2 && t < 15) threatless += none;  // presence < 0.15 for the first episodes
      if (t > 120) full += both;                // presence 1 from 400 env steps on
      if (t > 120) {
        EXPECT_TRUE(both) << t;
      }
    }
  }
  EXPECT_GT(threatless, 0);
  EXPECT_GT(full, 0);
}

}  // namespace
}  // namespace dtd3::actor
