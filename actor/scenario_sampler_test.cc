#include "actor/scenario_sampler.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "actor/rollout_worker.h"
#include "common/perception/observation_pipeline.h"

namespace dtd3::actor {
namespace {

config::ActorConfig Mixture(config::ActorConfig::MixtureSampling sampling, const std::vector<double>& weights) {
  config::ActorConfig a;
  a.set_mixture_sampling(sampling);
  for (size_t i = 0; i < weights.size(); ++i) {
    config::MixtureScenario* s = a.add_mixture();
    s->set_name("m" + std::to_string(i));
    s->set_static_obstacles(static_cast<int>(i % 4));
    s->set_dynamic_obstacles(static_cast<int>(i + 1));
    s->set_weight(weights[i]);
  }
  return a;
}

// Pearson's chi-square of 20,000 draws against the weights, 4 degrees of
// freedom: the 0.999 quantile is 18.47, so a correct sampler fails this
// one time in a thousand seeds (this seed is fixed); a sampler off by a
// few percent on one scenario gives hundreds.
TEST(ScenarioSamplerTest, FixedWeightFrequenciesMatchTheWeights) {
  const std::vector<double> w = {1, 2, 3, 0.5, 3.5};
  ScenarioSampler sampler(Mixture(config::ActorConfig::FIXED_WEIGHTS, w), 7);
  const int n = 20000;
  std::vector<int> counts(w.size(), 0);
  for (int k = 0; k < n; ++k) ++counts[sampler.Draw()];
  double chi2 = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    const double expected = n * w[i] / 10.0;
    chi2 += (counts[i] - expected) * (counts[i] - expected) / expected;
    EXPECT_DOUBLE_EQ(sampler.probability(static_cast<int>(i)), w[i] / 10.0);
  }
  EXPECT_LT(chi2, 18.47);
}

TEST(ScenarioSamplerTest, FailureRateSamplingMovesEpisodesToTheScenarioThatFails) {
  ScenarioSampler sampler(Mixture(config::ActorConfig::FAILURE_RATE, {1, 1}), 3);
  EXPECT_DOUBLE_EQ(sampler.probability(0), 0.5);  // both start at failure rate 1
  for (int k = 0; k < 300; ++k) {
    sampler.Record(0, /*success=*/true);
    sampler.Record(1, /*success=*/false);
  }
  // f_0 = 0.98^300 ~ 0.002, f_1 = 1: P(0) = 0.102 / (0.102 + 1.1).
  const double f0 = std::pow(0.98, 300);
  EXPECT_NEAR(sampler.failure_rate(0), f0, 1e-9);
  EXPECT_DOUBLE_EQ(sampler.failure_rate(1), 1.0);
  EXPECT_NEAR(sampler.probability(0), (0.1 + f0) / (0.1 + f0 + 1.1), 1e-9);
  int zero = 0;
  for (int k = 0; k < 10000; ++k) zero += sampler.Draw() == 0;
  EXPECT_NEAR(zero / 10000.0, sampler.probability(0), 0.015);  // 3.3 sd of a binomial at p 0.085
  EXPECT_GT(zero, 0);                                          // the floor keeps it in play
  EXPECT_EQ(sampler.episodes(0), 300);
  EXPECT_EQ(sampler.successes(0), 300);
}

TEST(ScenarioSamplerTest, RejectsBadWeightsAndCountsByName) {
  EXPECT_DEATH(ScenarioSampler(Mixture(config::ActorConfig::FIXED_WEIGHTS, {0, 0}), 1), "check failed");
  EXPECT_DEATH(ScenarioSampler(Mixture(config::ActorConfig::FIXED_WEIGHTS, {1, -1}), 1),
               "actor.mixture\\[1\\].weight \\(-1");
  EXPECT_TRUE(ScenarioSampler(config::ActorConfig(), 1).empty());
}

class Still : public policy::BatchPolicy {
 public:
  std::string name() const override { return "still"; }
  int obs_dim() const override { return env::kObsDim; }
  int act_dim() const override { return env::kActDim; }
  void Act(const float*, int n, float* actions) override {
    for (int i = 0; i < 2 * n; ++i) actions[i] = 0.0f;
  }
};

// Every episode of every copy plays the counts of the scenario the worker
// says it plays, and the sampler hears every finished episode.
TEST(ScenarioSamplerTest, TheRolloutWorkerPlaysTheDrawnScenariosCounts) {
  config::EnvConfig env;
  env.set_observation(config::EnvConfig::PAPER);
  env.set_max_steps(3);
  config::ActorConfig a = Mixture(config::ActorConfig::FIXED_WEIGHTS, {1, 1, 1});
  a.set_num_envs(4);
  a.set_warmup_steps(0);
  a.set_exploration_noise(0.0);
  a.set_batch_transitions(16);
  Still policy;
  perception::IdentityPipeline pipeline;
  RolloutWorker worker(env, a, &policy, &pipeline);
  std::vector<int> seen(3, 0);
  std::vector<float> data;
  std::vector<uint8_t> flags;
  for (int t = 0; t < 60; ++t) {
    for (int i = 0; i < worker.num_envs(); ++i) {
      const int s = worker.scenario(i);
      ASSERT_GE(s, 0);
      ++seen[s];
      EXPECT_EQ(static_cast<int>(worker.envs().env(i).threats().size()), s + 1) << "copy " << i << " tick " << t;
      EXPECT_EQ(static_cast<int>(worker.envs().env(i).static_obstacles().size()), s % 4) << "copy " << i;
    }
    worker.Tick();
    worker.TakeBatch(1000, &data, &flags);
  }
  int64_t episodes = 0;
  for (int s = 0; s < 3; ++s) {
    EXPECT_GT(seen[s], 20) << s;
    episodes += worker.mixture().episodes(s);
  }
  EXPECT_EQ(episodes, worker.episodes());
}

}  // namespace
}  // namespace dtd3::actor
