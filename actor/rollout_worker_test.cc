#include "actor/rollout_worker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/env/uav_env.h"
#include "common/nn/policy.h"
#include "common/perception/perception_pipeline.h"
#include "common/policy/network_policy.h"

namespace dtd3::actor {
namespace {

using perception::IdentityPipeline;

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
    const float a = data[l.action(n) + j];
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

// agent.collision_cost_horizon: the record a collision ends carries the
// cost-to-go of an absorbing unsafe state; every other record, and the
// episode metrics, are those of the same worker without it.
TEST(RolloutWorkerTest, ACollisionsRecordCarriesTheCostToGoOfAnAbsorbingUnsafeState) {
  EXPECT_DOUBLE_EQ(RolloutWorker::CollisionCostToGo(0, 0.9), 0.0);
  EXPECT_DOUBLE_EQ(RolloutWorker::CollisionCostToGo(1, 0.9), 0.0);
  EXPECT_NEAR(RolloutWorker::CollisionCostToGo(3, 0.9), 0.9 + 0.81, 1e-12);
  config::EnvConfig env_cfg = ShortEpisodes();
  env_cfg.set_max_steps(120);
  env_cfg.set_dynamic_obstacles(5);  // hunting threats catch a UAV flying straight on
  env_cfg.set_static_obstacles(4);
  CountingPolicy p1, p2;
  IdentityPipeline pipe1, pipe2;
  RolloutWorker plain(env_cfg, Actor(1, 0), &p1, &pipe1, 1, 0.99);
  RolloutWorker absorbing(env_cfg, Actor(1, 0), &p2, &pipe2, 1, 0.99);
  const double extra = RolloutWorker::CollisionCostToGo(20, 0.99);
  absorbing.set_collision_extra_cost(extra);
  int collisions = 0, other_ends = 0;
  for (int tick = 0; tick < 3000 && (collisions < 2 || other_ends < 1); ++tick) {
    plain.Tick();
    absorbing.Tick();
    const int pending = plain.pending();
    if (pending == 0) continue;
    ASSERT_EQ(absorbing.pending(), pending);
    std::vector<float> d1, d2;
    std::vector<uint8_t> f1, f2;
    ASSERT_EQ(plain.TakeBatch(pending, &d1, &f1), pending);
    ASSERT_EQ(absorbing.TakeBatch(pending, &d2, &f2), pending);
    ASSERT_EQ(f1, f2);
    const std::vector<env::EpisodeMetrics> e1 = plain.TakeEpisodes(), e2 = absorbing.TakeEpisodes();
    ASSERT_EQ(e1.size(), e2.size());
    const dds::TransitionLayout l = plain.layout();
    for (int j = 0; j < pending; ++j) {
      float expected = d1[l.cost(pending) + j];
      if (f1[l.terminated(pending) + j] != 0) {
        ASSERT_EQ(e1.size(), 1u);  // one copy, n_step 1: the record that ends a batch's episode
        ASSERT_EQ(e2[0].episode_cost, e1[0].episode_cost);  // metrics keep the environment's cost
        if (e1[0].outcome == env::Outcome::kCollision) {
          expected += static_cast<float>(extra);
          ++collisions;
        } else {
          ++other_ends;
        }
      }
      EXPECT_FLOAT_EQ(d2[l.cost(pending) + j], expected) << j;
    }
    for (size_t k = 0; k < d1.size(); ++k) {
      if (k >= l.cost(pending) && k < l.cost(pending) + static_cast<size_t>(pending)) continue;
      ASSERT_EQ(d1[k], d2[k]) << k;
    }
  }
  EXPECT_GE(collisions, 2);
  EXPECT_GE(other_ends, 1);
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

// Records every pipeline call, to check the call pattern of the worker.
class RecordingPipeline : public perception::ObservationPipeline {
 public:
  struct Call {
    std::vector<int> copies;
    std::vector<uint8_t> starts;
    std::vector<float> uav_x_obs, uav_x_frame;  // obs field vs the frame it came from
  };
  int obs_dim() const override { return env::kObsDim; }
  int state_dim() const override { return env::kObsDim; }
  void Process(const perception::PipelineRows& rows, float* states) override {
    Call c;
    for (int j = 0; j < rows.n; ++j) {
      c.copies.push_back(rows.copies[j]);
      c.starts.push_back(rows.episode_start[j]);
      c.uav_x_obs.push_back(rows.obs[j * env::kObsDim + env::kObsUavPos]);
      c.uav_x_frame.push_back(static_cast<float>(rows.frames[j]->uav_pos.x / 100.0));  // default arena 100 m
    }
    std::copy_n(rows.obs, rows.n * env::kObsDim, states);
    calls.push_back(c);
  }
  std::vector<Call> calls;
};

// One call for all K copies per tick (ended episodes with their final
// observation and frame), then one for the restarted copies flagged as
// episode starts; the constructor's call starts every copy.
TEST(RolloutWorkerTest, CallsThePipelineOncePerTickForAllCopiesThenForTheRestartedOnes) {
  CountingPolicy policy;
  RecordingPipeline pipeline;
  const int k = 3;
  RolloutWorker worker(ShortEpisodes(), Actor(k, 0), &policy, &pipeline);
  ASSERT_EQ(pipeline.calls.size(), 1u);
  EXPECT_EQ(pipeline.calls[0].copies, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(pipeline.calls[0].starts, (std::vector<uint8_t>{1, 1, 1}));
  int restart_calls = 0;
  for (int t = 0; t < 20; ++t) {
    const size_t before = pipeline.calls.size();
    const int64_t episodes = worker.episodes();
    worker.Tick();
    const int ended = static_cast<int>(worker.episodes() - episodes);
    ASSERT_EQ(pipeline.calls.size(), before + (ended > 0 ? 2 : 1)) << t;
    const RecordingPipeline::Call& all = pipeline.calls[before];
    EXPECT_EQ(all.copies, (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(all.starts, (std::vector<uint8_t>(k, 0)));
    if (ended > 0) {
      ++restart_calls;
      const RecordingPipeline::Call& restart = pipeline.calls[before + 1];
      EXPECT_EQ(static_cast<int>(restart.copies.size()), ended);
      EXPECT_EQ(restart.starts, (std::vector<uint8_t>(ended, 1)));
    }
    // Every row's observation was built from the frame handed with it.
    for (size_t c = before; c < pipeline.calls.size(); ++c) {
      for (size_t j = 0; j < pipeline.calls[c].copies.size(); ++j) {
        EXPECT_FLOAT_EQ(pipeline.calls[c].uav_x_obs[j], pipeline.calls[c].uav_x_frame[j]) << t;
      }
    }
  }
  EXPECT_GE(restart_calls, 2);  // 7-step episodes over 20 ticks
}

// With the perception front end the worker's records carry the pipeline's
// states: the same copy stepped by hand through a PerceptionPipeline of its
// own (final frame at an episode end, then the reset frame as a start)
// gives the same s and s'.
TEST(RolloutWorkerTest, RecordsCarryThePerceptionPipelinesStates) {
  config::Config cfg;
  *cfg.mutable_env() = ShortEpisodes();
  cfg.mutable_perception()->set_pag_kf(true);
  const int sd = policy::PolicyStateDim(cfg);
  ASSERT_EQ(sd, env::kObsDim + policy::kFusedExtraDim);
  class FixedPolicy : public policy::BatchPolicy {
   public:
    explicit FixedPolicy(int dim) : dim_(dim) {}
    std::string name() const override { return "fixed"; }
    int obs_dim() const override { return dim_; }
    int act_dim() const override { return env::kActDim; }
    void Act(const float*, int n, float* actions) override {
      for (int i = 0; i < n; ++i) actions[2 * i] = 1.0f, actions[2 * i + 1] = 0.2f;
    }

   private:
    int dim_;
  } policy(sd);
  perception::PerceptionPipeline pipeline(cfg);
  RolloutWorker worker(cfg.env(), Actor(1, 0), &policy, &pipeline);
  EXPECT_EQ(worker.layout().obs_dim, sd);

  env::VecEnv reference(cfg.env(), 1, Actor(1, 0).seed());
  perception::PerceptionPipeline mine(cfg);
  std::vector<float> obs(env::kObsDim), final_obs(env::kObsDim), s(sd), next(sd);
  std::vector<env::SensorFrame> final_frame(1);
  const int copy = 0;
  const uint8_t start = 1, go_on = 0;
  reference.Reset(obs.data());
  const env::SensorFrame* frame = &reference.env(0).sensor();
  mine.Process({1, &copy, obs.data(), &frame, &start}, s.data());
  const int ticks = 16;  // two 7-step episodes and a bit
  for (int t = 0; t < ticks; ++t) worker.Tick();
  std::vector<float> data;
  std::vector<uint8_t> flags;
  const int n = worker.TakeBatch(ticks, &data, &flags);
  ASSERT_EQ(n, ticks);
  const dds::TransitionLayout l = worker.layout();
  const float action[2] = {1.0f, 0.2f};
  int episodes = 0;
  for (int j = 0; j < n; ++j) {
    env::StepResult r;
    env::EpisodeMetrics m;
    reference.Step(action, obs.data(), final_obs.data(), &r, &m, final_frame.data());
    const bool done = r.terminated || r.truncated;
    frame = done ? &final_frame[0] : &reference.env(0).sensor();
    mine.Process({1, &copy, (done ? final_obs : obs).data(), &frame, &go_on}, next.data());
    for (int d = 0; d < sd; ++d) {
      ASSERT_EQ(data[l.obs(n) + j * sd + d], s[d]) << "transition " << j << " field " << d;
      ASSERT_EQ(data[l.next_obs(n) + j * sd + d], next[d]) << "transition " << j << " field " << d;
    }
    if (done) {
      ++episodes;
      frame = &reference.env(0).sensor();
      mine.Process({1, &copy, obs.data(), &frame, &start}, s.data());
    } else {
      s = next;
    }
  }
  EXPECT_GE(episodes, 2);
}

// ------------------------------------------- exploration by sampling

// A Gaussian-head policy network whose action distribution is the same
// tanh(N(mean, std^2)) everywhere (every weight 0, fc3.bias = [mean, log std]).
nn::PolicyNetwork ConstantGaussian(float mean, float std) {
  nn::PolicyNetwork net(env::kObsDim, env::kActDim, 8, 0, nn::PolicyHead::kGaussian);
  std::vector<float> flat(net.num_parameters(), 0.0f);
  for (int i = 0; i < env::kObsDim; ++i) flat[env::kObsDim + i] = 1.0f;
  const size_t bias = flat.size() - 2 * env::kActDim;
  for (int j = 0; j < env::kActDim; ++j) {
    flat[bias + j] = mean;
    flat[bias + env::kActDim + j] = std::log(std);
  }
  net.LoadFlatParameters(flat);
  return net;
}

struct Spread {
  double mean = 0, std = 0;  // of atanh(a) over every action component
  double min = 1, max = -1;  // of a
};

Spread ActionSpread(RolloutWorker& worker, int ticks) {
  for (int t = 0; t < ticks; ++t) worker.Tick();
  std::vector<float> data;
  std::vector<uint8_t> flags;
  const int n = worker.TakeBatch(worker.pending(), &data, &flags);
  const dds::TransitionLayout l = worker.layout();
  Spread s;
  double sum = 0, sq = 0;
  const int m = n * env::kActDim;
  for (int j = 0; j < m; ++j) {
    const double a = data[l.action(n) + j];
    s.min = std::min(s.min, a);
    s.max = std::max(s.max, a);
    const double u = std::atanh(std::clamp(a, -0.999999, 0.999999));
    sum += u;
    sq += u * u;
  }
  s.mean = sum / m;
  s.std = std::sqrt(std::max(0.0, sq / m - s.mean * s.mean));
  return s;
}

// A SAC actor explores by sampling its own tanh-Gaussian: with
// exploration_noise 0 its actions still spread, with the policy's std; a
// deterministic policy with noise 0 does not spread at all.
TEST(RolloutWorkerTest, ASamplingPolicyExploresWithItsOwnStdAndNoActorNoise) {
  nn::PolicyNetwork gaussian = ConstantGaussian(0.1f, 0.3f);
  policy::NetworkPolicy sampling(&gaussian, "sac");
  ASSERT_TRUE(sampling.samples_exploration());
  IdentityPipeline pipeline;
  config::ActorConfig a = Actor(8, 0);
  a.set_batch_transitions(256);
  RolloutWorker worker(ShortEpisodes(), a, &sampling, &pipeline);
  const Spread s = ActionSpread(worker, 250);  // 4000 actions
  EXPECT_NEAR(s.mean, 0.1, 0.03);
  EXPECT_NEAR(s.std, 0.3, 0.02);

  // Actor noise is not added on top of the policy's own sampling.
  a.set_exploration_noise(0.5);
  RolloutWorker noisy(ShortEpisodes(), a, &sampling, &pipeline);
  EXPECT_NEAR(ActionSpread(noisy, 250).std, 0.3, 0.02);

  // The same network without sampling (the deterministic action tanh(0.1)), noise 0: no spread.
  nn::PolicyNetwork det(env::kObsDim, env::kActDim, 8, 0);
  std::vector<float> flat(det.num_parameters(), 0.0f);
  flat[flat.size() - 1] = flat[flat.size() - 2] = 0.1f;
  det.LoadFlatParameters(flat);
  policy::NetworkPolicy deterministic(&det, "td3");
  ASSERT_FALSE(deterministic.samples_exploration());
  RolloutWorker still(ShortEpisodes(), Actor(8, 0), &deterministic, &pipeline);
  const Spread d = ActionSpread(still, 50);
  EXPECT_FLOAT_EQ(static_cast<float>(d.min), std::tanh(0.1f));
  EXPECT_FLOAT_EQ(static_cast<float>(d.max), std::tanh(0.1f));
}

// The draws come from the worker's generator (actor.seed): reproducible,
// and different for a different seed.
TEST(RolloutWorkerTest, SampledExplorationIsReproducibleFromTheActorSeed) {
  nn::PolicyNetwork gaussian = ConstantGaussian(0.0f, 0.5f);
  policy::NetworkPolicy sampling(&gaussian, "sac");
  IdentityPipeline pipeline;
  auto actions = [&](uint64_t seed) {
    config::ActorConfig a = Actor(4, 0);
    a.set_seed(seed);
    RolloutWorker worker(ShortEpisodes(), a, &sampling, &pipeline);
    for (int t = 0; t < 5; ++t) worker.Tick();
    std::vector<float> data;
    std::vector<uint8_t> flags;
    const int n = worker.TakeBatch(20, &data, &flags);
    const dds::TransitionLayout l = worker.layout();
    return std::vector<float>(data.begin() + l.action(n), data.begin() + l.action(n) + n * env::kActDim);
  };
  EXPECT_EQ(actions(3), actions(3));
  EXPECT_NE(actions(3), actions(4));
}

}  // namespace
}  // namespace dtd3::actor
