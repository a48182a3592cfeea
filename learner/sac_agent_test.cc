#include "learner/sac_agent.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/nn/policy.h"
#include "idl/config.pb.h"
#include "learner/agent.h"
#include "learner/agent_factory.h"
#include "learner/checkpoint.h"
#include "learner/point_mass_test_util.h"
#include "learner/td3_agent.h"
#include "learner/test_util.h"

namespace dtd3::learner {
namespace {

using testing::EvaluateFinalDistance;
using testing::OwnedBatch;
using testing::TrainOnPointMassWith;
using testing::RandomBatch;
using testing::ScopedTestDir;

config::AgentConfig SacConfig(int hidden = 32, uint64_t seed = 1) {
  config::AgentConfig c = testing::SmallConfig(hidden, seed);
  c.set_kind(config::AgentConfig::SAC);
  return c;
}

std::vector<float> Actions(const Agent& agent, const std::vector<float>& obs) {
  const int n = static_cast<int>(obs.size()) / agent.obs_dim();
  std::vector<float> a(n * agent.act_dim());
  agent.Act(obs.data(), n, a.data());
  return a;
}

// The flat vector (nn::FlattenParameters order) of an Mlp in -> h -> h -> out
// whose every weight is 0 and whose output bias is `bias`: a constant network.
std::vector<float> ConstantMlp(int in, int hidden, const std::vector<float>& bias) {
  const int out = static_cast<int>(bias.size());
  std::vector<float> flat(static_cast<size_t>(hidden) * in + hidden + hidden * hidden + hidden + out * hidden, 0.0f);
  flat.insert(flat.end(), bias.begin(), bias.end());
  return flat;
}

// ---------------------------------------------------------------- learning

// The point mass of learner/point_mass_test_util.h.
TEST(SacAgentTest, LearnsToReachTheOriginOfAPointMass) {
  config::AgentConfig c = SacConfig(/*hidden=*/64, /*seed=*/3);
  c.set_actor_lr(1e-3);  // as in the TD3 test: faster than the defaults so the test is short
  c.set_critic_lr(1e-3);
  c.set_gamma(0.9);
  SacAgent agent(c, 2, 2);
  const float initial_distance = EvaluateFinalDistance(agent);

  const int kWarmup = 500, kSteps = 5000;
  double entropy = 0, alpha = 0;
  std::normal_distribution<float> normal(0.0f, 1.0f);
  TrainOnPointMassWith(
      &agent, kSteps, kWarmup, /*seed=*/7,
      [&](const float* s, float* a, std::mt19937& rng) {  // SAC explores by sampling its own policy
        const float eps[2] = {normal(rng), normal(rng)};
        float log_prob;
        agent.SampleActions(s, 1, eps, a, &log_prob);
      },
      [&](const UpdateStats& stats) {
        entropy = *stats.metrics.Find("entropy");
        alpha = *stats.metrics.Find("alpha");
      });
  const float final_distance = EvaluateFinalDistance(agent);
  EXPECT_GT(initial_distance, 0.3f);
  EXPECT_LT(final_distance, 0.05f) << "initial " << initial_distance << ", entropy " << entropy << ", alpha " << alpha;
  EXPECT_EQ(agent.updates(), kSteps - kWarmup);
  std::printf("SAC point mass: final distance %.4f (initial %.4f), entropy %.3f, alpha %.4f\n", final_distance,
              initial_distance, entropy, alpha);
}

// -------------------------------------------------------------- temperature

// The temperature follows the entropy: a fresh policy (std ~1 per action,
// entropy well above the target -2) lowers alpha at every update; a policy
// forced to std e^-4 (entropy ~ -5) raises it at every update.
TEST(SacAgentTest, TemperatureMovesTowardTheTargetEntropy) {
  config::AgentConfig c = SacConfig(32, 5);
  c.set_actor_lr(1e-7);  // keep the policy (and so its entropy) where it is
  const OwnedBatch b = RandomBatch(64, 5, 2, 21);
  auto run = [&](SacAgent& agent, double* first_entropy) {
    std::vector<double> alphas = {agent.alpha()};
    for (int i = 0; i < 30; ++i) {
      const UpdateStats stats = agent.Update(b.view());
      if (i == 0) *first_entropy = *stats.metrics.Find("entropy");
      EXPECT_NEAR(*stats.metrics.Find("alpha"), alphas.back(), 1e-7) << "alpha used by update " << i;
      alphas.push_back(agent.alpha());
    }
    return alphas;
  };

  SacAgent wide(c, 5, 2);
  EXPECT_NEAR(wide.alpha(), kSacInitialAlpha, 1e-6);
  EXPECT_EQ(wide.target_entropy(), -2.0);
  double entropy = 0;
  const std::vector<double> falling = run(wide, &entropy);
  EXPECT_GT(entropy, -2.0 + 1.0);
  for (size_t i = 1; i < falling.size(); ++i) EXPECT_LT(falling[i], falling[i - 1]) << i;

  SacAgent narrow(c, 5, 2);
  narrow.SetNetworkParameters("actor", ConstantMlp(5, 32, {0.0f, 0.0f, -4.0f, -4.0f}));
  const std::vector<double> rising = run(narrow, &entropy);
  EXPECT_LT(entropy, -2.0 - 1.0);
  EXPECT_NEAR(entropy, 2 * (0.5 * std::log(2 * M_PI * M_E) - 4.0), 0.3);  // Gaussian entropy, std e^-4, near tanh(0)
  for (size_t i = 1; i < rising.size(); ++i) EXPECT_GT(rising[i], rising[i - 1]) << i;
  // Adam steps of about kSacAlphaLr per update in log_alpha.
  EXPECT_NEAR(std::log(rising.back() / rising.front()), 30 * kSacAlphaLr, 10 * kSacAlphaLr);
}

// ------------------------------------------------------------------ policy

// log pi of the tanh-Gaussian, computed here in double from the definition:
// log N(u; mean, std) - sum log(1 - tanh(u)^2).
TEST(SacAgentTest, SampleIsReparameterisedAndLogProbHasTheTanhCorrection) {
  SacAgent agent(SacConfig(16), 3, 2);
  const double mean[2] = {0.3, -0.8}, log_std[2] = {-0.5, 0.4};
  agent.SetNetworkParameters("actor", ConstantMlp(3, 16, {0.3f, -0.8f, -0.5f, 0.4f}));
  const int n = 16;
  const OwnedBatch b = RandomBatch(n, 3, 2, 31);
  std::vector<float> eps(n * 2), actions(n * 2), log_probs(n);
  std::mt19937 rng(4);
  std::normal_distribution<float> normal;
  for (float& e : eps) e = 2.0f * normal(rng);
  agent.SampleActions(b.obs.data(), n, eps.data(), actions.data(), log_probs.data());
  for (int i = 0; i < n; ++i) {
    double expected = 0;
    for (int j = 0; j < 2; ++j) {
      const double u = mean[j] + std::exp(log_std[j]) * eps[2 * i + j];
      EXPECT_NEAR(actions[2 * i + j], std::tanh(u), 1e-6);
      const double z = (u - mean[j]) / std::exp(log_std[j]);
      const double t = std::tanh(u);
      expected += -0.5 * z * z - log_std[j] - 0.5 * std::log(2 * M_PI) - std::log(1 - t * t);
    }
    EXPECT_NEAR(log_probs[i], expected, 2e-4 * std::max(1.0, std::abs(expected))) << i;
  }
  // Act is the deterministic tanh(mean).
  const std::vector<float> a = Actions(agent, b.obs);
  for (int i = 0; i < n; ++i) {
    EXPECT_FLOAT_EQ(a[2 * i], std::tanh(0.3f));
    EXPECT_FLOAT_EQ(a[2 * i + 1], std::tanh(-0.8f));
  }
}

TEST(SacAgentTest, ActorParametersLoadBitExactlyIntoTheGaussianPolicyNetwork) {
  SacAgent agent(SacConfig(48), 7, 2);
  const OwnedBatch b = RandomBatch(32, 7, 2, 10);
  for (int i = 0; i < 3; ++i) agent.Update(b.view());
  std::vector<float> flat;
  agent.ActorParameters(&flat);
  nn::PolicyNetwork policy(7, 2, 48, 0, nn::PolicyHead::kGaussian);
  ASSERT_EQ(policy.LayoutHash(), agent.PolicyLayoutHash());
  EXPECT_NE(nn::PolicyNetwork(7, 2, 48).LayoutHash(), agent.PolicyLayoutHash());  // a TD3 actor rejects SAC weights
  ASSERT_EQ(policy.num_parameters(), flat.size());
  policy.LoadFlatParameters(flat);
  EXPECT_EQ(policy.FlatParameters(), flat);
  const OwnedBatch probe = RandomBatch(20, 7, 2, 11);
  std::vector<float> forward(40), sampled(40), zeros(40, 0.0f), learner_sample(40), log_probs(20);
  policy.Forward(probe.obs.data(), 20, forward.data());
  EXPECT_EQ(forward, Actions(agent, probe.obs));  // bit-exact
  policy.Sample(probe.obs.data(), 20, zeros.data(), sampled.data());
  EXPECT_EQ(sampled, forward);
  std::vector<float> eps(40);
  std::mt19937 rng(2);
  std::normal_distribution<float> normal;
  for (float& e : eps) e = normal(rng);
  policy.Sample(probe.obs.data(), 20, eps.data(), sampled.data());
  agent.SampleActions(probe.obs.data(), 20, eps.data(), learner_sample.data(), log_probs.data());
  for (int i = 0; i < 40; ++i) EXPECT_NEAR(sampled[i], learner_sample[i], 1e-6f) << i;  // the same distribution
}

// ------------------------------------------------------------------ target

TEST(SacAgentTest, TerminatedTargetIsTheScaledReward) {
  config::AgentConfig c = SacConfig();
  c.set_reward_scale(0.25);
  SacAgent agent(c, 5, 2);
  OwnedBatch b = RandomBatch(16, 5, 2, 1);
  b.terminated.assign(16, 1.0f);
  const std::vector<float> y = agent.ComputeTargets(b.view());
  for (int i = 0; i < 16; ++i) EXPECT_FLOAT_EQ(y[i], 0.25f * b.reward[i]) << i;
}

// n-step: same networks and draws give y_n - r = gamma^(n-1) (y_1 - r).
TEST(SacAgentTest, NStepTargetsBootstrapWithGammaToTheN) {
  config::AgentConfig one = SacConfig(32, 4), three = one;
  three.set_n_step(3);
  SacAgent a(one, 5, 2), b(three, 5, 2);
  const OwnedBatch batch = RandomBatch(16, 5, 2, 8);
  const std::vector<float> y1 = a.ComputeTargets(batch.view()), y3 = b.ComputeTargets(batch.view());
  for (int i = 0; i < batch.size; ++i) {
    EXPECT_NEAR(y3[i] - batch.reward[i], 0.99 * 0.99 * (y1[i] - batch.reward[i]), 1e-5) << i;
  }
}

// With constant target critics (Q'1 = 1, Q'2 = 2) and a constant policy
// N(0, e^-5) per action (tanh is then almost the identity),
// E[log pi] = A (-1/2 - log_std - log(2 pi) / 2), so the batch mean of
// y - r is gamma (1 - alpha E[log pi]): the minimum of the twins (1, not 2)
// minus the entropy term, with its sign.
TEST(SacAgentTest, TargetIsTheSoftMinimumOfTheTwinTargets) {
  SacAgent agent(SacConfig(16), 3, 2);
  agent.SetNetworkParameters("actor", ConstantMlp(3, 16, {0.0f, 0.0f, -5.0f, -5.0f}));
  agent.SetNetworkParameters("critic1_target", ConstantMlp(5, 16, {1.0f}));
  agent.SetNetworkParameters("critic2_target", ConstantMlp(5, 16, {2.0f}));
  const int n = 4096;
  const OwnedBatch b = RandomBatch(n, 3, 2, 5);
  const std::vector<float> y = agent.ComputeTargets(b.view());
  double mean = 0;
  for (int i = 0; i < n; ++i) mean += (y[i] - b.reward[i]) / n;
  const double expected_log_pi = 2 * (-0.5 + 5.0 - 0.5 * std::log(2 * M_PI));
  EXPECT_NEAR(mean, 0.99 * (1.0 - kSacInitialAlpha * expected_log_pi), 0.02);
}

// ------------------------------------------------------------------ update

TEST(SacAgentTest, StatsReportPreUpdateTdErrorsMeanQAndMetrics) {
  SacAgent probe(SacConfig(), 5, 2), agent(SacConfig(), 5, 2);  // same seed: identical networks and draws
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
  EXPECT_TRUE(stats.actor_updated);
  ASSERT_EQ(stats.metrics.size(), 3);
  EXPECT_NEAR(*stats.metrics.Find("alpha"), kSacInitialAlpha, 1e-6);
  const double entropy = *stats.metrics.Find("entropy");
  EXPECT_TRUE(std::isfinite(entropy));
  // L_alpha = -log_alpha (log pi + H_target) averaged = log_alpha (entropy - H_target).
  EXPECT_NEAR(*stats.metrics.Find("alpha_loss"), std::log(kSacInitialAlpha) * (entropy - probe.target_entropy()), 1e-4);
}

TEST(SacAgentTest, ActorStepsEveryUpdateWhateverThePolicyDelay) {
  config::AgentConfig c = SacConfig();
  c.set_policy_delay(3);
  SacAgent agent(c, 5, 2);
  const OwnedBatch b = RandomBatch(32, 5, 2, 5);
  std::vector<float> before, after;
  agent.ActorParameters(&before);
  for (int i = 0; i < 4; ++i) {
    const double alpha = agent.alpha();
    EXPECT_TRUE(agent.Update(b.view()).actor_updated) << i;
    agent.ActorParameters(&after);
    EXPECT_NE(after, before) << i;
    EXPECT_NE(agent.alpha(), alpha) << i;
    before = after;
  }
}

TEST(SacAgentTest, ZeroImportanceWeightRemovesAnItemFromTheCriticLoss) {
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
    SacAgent agent(SacConfig(), 5, 2);
    for (int i = 0; i < 3; ++i) agent.Update(b.view());
    std::vector<float> params, q1(16), q2(16);
    agent.ActorParameters(&params);
    agent.QValues(probe.obs.data(), probe.act.data(), 16, q1.data(), q2.data());
    params.insert(params.end(), q1.begin(), q1.end());
    params.insert(params.end(), q2.begin(), q2.end());
    params.push_back(static_cast<float>(agent.alpha()));
    return params;
  };
  EXPECT_EQ(train(base, 0.0f), train(changed, 0.0f));
  EXPECT_NE(train(base, 1.0f), train(changed, 1.0f));  // control
}

TEST(SacAgentTest, SameSeedAndBatchesGiveTheSameRun) {
  const OwnedBatch b = RandomBatch(16, 5, 2, 8);
  auto run = [&](uint64_t seed) {
    SacAgent agent(SacConfig(32, seed), 5, 2);
    for (int i = 0; i < 4; ++i) agent.Update(b.view());
    std::vector<float> p;
    agent.ActorParameters(&p);
    return p;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

TEST(SacAgentTest, RejectsMismatchedBatchesAndBadDimensions) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  SacAgent agent(SacConfig(), 5, 2);
  OwnedBatch b = RandomBatch(4, 5, 2, 9);
  Batch view = b.view();
  view.act_dim = 3;
  EXPECT_DEATH(agent.Update(view), "check failed");
  view = b.view();
  view.terminated = nullptr;
  EXPECT_DEATH(agent.Update(view), "check failed");
  view = b.view();
  view.size = 0;
  EXPECT_DEATH(agent.Update(view), "check failed");
  EXPECT_NO_THROW(agent.Update(b.view(/*with_weights=*/false)));
  EXPECT_DEATH(SacAgent(SacConfig(), 0, 2), "check failed");
  EXPECT_DEATH(SacAgent(SacConfig(0), 5, 2), "check failed");
  EXPECT_DEATH(agent.SetNetworkParameters("actor_target", {}), "check failed");
}

// -------------------------------------------------------------- checkpoint

struct Snapshot {
  std::vector<float> actor, actions, q1, q2;
  double alpha = 0;
  bool operator==(const Snapshot& o) const {
    return actor == o.actor && actions == o.actions && q1 == o.q1 && q2 == o.q2 && alpha == o.alpha;
  }
};

Snapshot Take(const SacAgent& agent, const OwnedBatch& probe) {
  Snapshot s;
  agent.ActorParameters(&s.actor);
  s.actions.resize(probe.act.size());
  agent.Act(probe.obs.data(), probe.size, s.actions.data());
  s.q1.resize(probe.size);
  s.q2.resize(probe.size);
  agent.QValues(probe.obs.data(), probe.act.data(), probe.size, s.q1.data(), s.q2.data());
  s.alpha = agent.alpha();
  return s;
}

TEST(SacAgentTest, CheckpointRoundTripResumesBitIdentically) {
  const ScopedTestDir scratch("dtd3_sac_");
  const std::string dir = scratch.path() + "/ckpt";
  config::AgentConfig c = SacConfig(32, 1);
  c.set_obs_norm(true);  // the statistics come back too
  OwnedBatch b = RandomBatch(32, 6, 2, 1);
  for (float& x : b.obs) x = 30.0f + 5.0f * x;
  const OwnedBatch probe = RandomBatch(16, 6, 2, 2);
  SacAgent saved(c, 6, 2);
  for (int i = 0; i < 5; ++i) saved.Update(b.view());
  ASSERT_TRUE(saved.Save(dir).ok());

  config::AgentConfig other = c;
  other.set_seed(99);
  SacAgent loaded(other, 6, 2);
  ASSERT_FALSE(Take(loaded, probe) == Take(saved, probe));  // Load has work to do
  ASSERT_TRUE(loaded.Load(dir).ok());
  EXPECT_EQ(loaded.updates(), 5);
  EXPECT_TRUE(Take(loaded, probe) == Take(saved, probe));
  // The next updates match bit for bit: optimisers (actor, critics,
  // temperature), targets, statistics and the generator all came back.
  for (int i = 0; i < 3; ++i) {
    const OwnedBatch next = RandomBatch(32, 6, 2, 10 + i);
    const UpdateStats x = saved.Update(next.view()), y = loaded.Update(next.view());
    EXPECT_EQ(x.critic_loss, y.critic_loss) << i;
    EXPECT_EQ(x.actor_loss, y.actor_loss) << i;
    EXPECT_EQ(x.td_errors, y.td_errors) << i;
    for (const char* name : {"alpha", "entropy", "alpha_loss"}) {
      EXPECT_EQ(*x.metrics.Find(name), *y.metrics.Find(name)) << name << " " << i;
    }
    EXPECT_TRUE(Take(loaded, probe) == Take(saved, probe)) << i;
  }
  EXPECT_EQ(saved.ComputeTargets(b.view()), loaded.ComputeTargets(b.view()));
}

TEST(SacAgentTest, EvaluationLoaderGivesTheDeterministicPolicy) {
  const ScopedTestDir scratch("dtd3_sac_");
  const std::string dir = scratch.path() + "/ckpt";
  const OwnedBatch b = RandomBatch(32, 6, 2, 3), probe = RandomBatch(16, 6, 2, 4);
  SacAgent agent(SacConfig(24), 6, 2);
  agent.Update(b.view());
  ASSERT_TRUE(agent.Save(dir).ok());
  const CheckpointManifest m = ReadManifest(dir).value();
  EXPECT_EQ(m.kind, "SAC");
  EXPECT_EQ(m.policy_head, nn::PolicyHead::kGaussian);
  const std::unique_ptr<nn::PolicyNetwork> policy = LoadPolicyFromCheckpoint(dir).value();
  EXPECT_EQ(policy->head(), nn::PolicyHead::kGaussian);
  EXPECT_EQ(policy->act_dim(), 2);
  EXPECT_EQ(policy->hidden(), 24);
  std::vector<float> actual(32);
  policy->Forward(probe.obs.data(), 16, actual.data());
  EXPECT_EQ(actual, Actions(agent, probe.obs));  // tanh(mean), bit-exact
}

TEST(SacAgentTest, CheckpointsOfAnotherKindAreRejectedByName) {
  const ScopedTestDir scratch("dtd3_sac_");
  const std::string td3_dir = scratch.path() + "/td3", sac_dir = scratch.path() + "/sac";
  config::AgentConfig td3_config = SacConfig();
  td3_config.set_kind(config::AgentConfig::TD3);
  Td3Agent td3(td3_config, 5, 2);
  ASSERT_TRUE(td3.Save(td3_dir).ok());
  SacAgent sac(SacConfig(), 5, 2);
  ASSERT_TRUE(sac.Save(sac_dir).ok());
  {
    const util::Status st = sac.Load(td3_dir);
    ASSERT_FALSE(st.ok()) << "SAC loaded a TD3 checkpoint";
    EXPECT_NE(st.message().find("kind (TD3)"), std::string::npos) << st;
  }
  EXPECT_FALSE(td3.Load(sac_dir).ok());
  EXPECT_EQ(ReadManifest(td3_dir)->policy_head, nn::PolicyHead::kDeterministic);
}

// A manifest written before the head existed has no policy_head line: it
// loads as the deterministic policy it is.
TEST(SacAgentTest, ManifestsWithoutAPolicyHeadLoadAsDeterministic) {
  const ScopedTestDir scratch("dtd3_sac_");
  const std::string dir = scratch.path() + "/td3";
  config::AgentConfig c = SacConfig();
  c.set_kind(config::AgentConfig::TD3);
  Td3Agent td3(c, 5, 2);
  ASSERT_TRUE(td3.Save(dir).ok());
  std::ifstream in(dir + "/manifest.txt");
  std::stringstream kept;
  std::string line;
  int dropped = 0;
  while (std::getline(in, line)) {
    if (line.rfind("policy_head ", 0) == 0) {
      ++dropped;
      continue;
    }
    kept << line << "\n";
  }
  in.close();
  ASSERT_EQ(dropped, 1);
  std::ofstream(dir + "/manifest.txt", std::ios::trunc) << kept.str();
  EXPECT_EQ(ReadManifest(dir)->policy_head, nn::PolicyHead::kDeterministic);
  const std::unique_ptr<nn::PolicyNetwork> policy = LoadPolicyFromCheckpoint(dir).value();
  EXPECT_EQ(policy->head(), nn::PolicyHead::kDeterministic);
  std::vector<float> flat;
  td3.ActorParameters(&flat);
  EXPECT_EQ(policy->FlatParameters(), flat);
}

TEST(SacAgentTest, MakeAgentBuildsSac) {
  const std::unique_ptr<Agent> agent = MakeAgent(SacConfig(), 5, 2);
  ASSERT_NE(dynamic_cast<SacAgent*>(agent.get()), nullptr);
  EXPECT_EQ(agent->PolicyLayoutHash(), nn::PolicyNetwork(5, 2, 32, 0, nn::PolicyHead::kGaussian).LayoutHash());
}

}  // namespace
}  // namespace dtd3::learner
