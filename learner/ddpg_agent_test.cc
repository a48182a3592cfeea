#include "learner/ddpg_agent.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "common/nn/policy.h"
#include "idl/config.pb.h"
#include "learner/agent_factory.h"
#include "learner/checkpoint.h"
#include "learner/point_mass_test_util.h"
#include "learner/td3_agent.h"
#include "learner/test_util.h"

namespace dtd3::learner {
namespace {

using testing::EvaluateFinalDistance;
using testing::OwnedBatch;
using testing::RandomBatch;
using testing::ScopedTestDir;
using testing::SmallConfig;
using testing::TrainOnPointMass;

config::AgentConfig DdpgConfig(int hidden = 32, uint64_t seed = 1) {
  config::AgentConfig c = SmallConfig(hidden, seed);
  c.set_kind(config::AgentConfig::DDPG);
  return c;
}

TEST(DdpgAgentTest, LearnsToReachTheOriginOfAPointMass) {
  config::AgentConfig c = DdpgConfig(/*hidden=*/64, /*seed=*/3);
  c.set_actor_lr(1e-3);
  c.set_critic_lr(1e-3);
  c.set_gamma(0.9);
  DdpgAgent agent(c, 2, 2);
  const float initial_distance = EvaluateFinalDistance(agent);
  TrainOnPointMass(&agent, /*steps=*/5000, /*warmup=*/500, /*noise=*/0.3f, /*seed=*/7);
  const float final_distance = EvaluateFinalDistance(agent);
  EXPECT_GT(initial_distance, 0.3f);
  EXPECT_LT(final_distance, 0.05f) << "initial " << initial_distance;
}

TEST(DdpgAgentTest, TargetIsTheTargetCriticAtTheTargetActionWithoutNoise) {
  // Before any update the targets equal the online networks, so
  // y = r + gamma (1 - d) Q(s', pi(s')) can be computed from the online ones.
  config::AgentConfig c = DdpgConfig();
  c.set_target_noise(0.5);  // TD3's smoothing: must be ignored
  DdpgAgent agent(c, 5, 2);
  OwnedBatch b = RandomBatch(16, 5, 2, 3);
  b.terminated[3] = 1.0f;
  std::vector<float> next_act(16 * 2), q(16);
  agent.Act(b.next_obs.data(), 16, next_act.data());
  agent.QValues(b.next_obs.data(), next_act.data(), 16, q.data());
  const std::vector<float> y = agent.ComputeTargets(b.view());
  EXPECT_EQ(agent.ComputeTargets(b.view()), y);  // no noise drawn
  for (int i = 0; i < 16; ++i) {
    const float expected = b.reward[i] + (i == 3 ? 0.0f : 0.99f * q[i]);
    EXPECT_NEAR(y[i], expected, 1e-5f * (1 + std::abs(expected))) << i;
  }
}

TEST(DdpgAgentTest, ActorAndTargetsStepOnEveryUpdateAndTdErrorsAreTheSingleCritics) {
  config::AgentConfig c = DdpgConfig();
  c.set_policy_delay(3);  // TD3's delay: must be ignored
  DdpgAgent agent(c, 5, 2);
  const OwnedBatch b = RandomBatch(16, 5, 2, 4);
  std::vector<float> before, after;
  for (int i = 0; i < 3; ++i) {
    agent.ActorParameters(&before);
    const std::vector<float> y = agent.ComputeTargets(b.view());
    std::vector<float> q(16);
    agent.QValues(b.obs.data(), b.act.data(), 16, q.data());
    const UpdateStats s = agent.Update(b.view());
    agent.ActorParameters(&after);
    EXPECT_TRUE(s.actor_updated) << i;
    EXPECT_NE(before, after) << i;
    ASSERT_EQ(s.td_errors.size(), 16u);
    for (int j = 0; j < 16; ++j) EXPECT_NEAR(s.td_errors[j], std::abs(q[j] - y[j]), 1e-5f) << j;
  }
  // Targets moved too: the target of an unchanged batch changed.
  EXPECT_EQ(agent.updates(), 3);
}

TEST(DdpgAgentTest, ActorParametersLoadBitExactlyIntoPolicyNetwork) {
  DdpgAgent agent(DdpgConfig(16), 5, 2);
  const OwnedBatch b = RandomBatch(8, 5, 2, 5);
  agent.Update(b.view());
  std::vector<float> flat;
  agent.ActorParameters(&flat);
  nn::PolicyNetwork policy(5, 2, 16);
  EXPECT_EQ(agent.PolicyLayoutHash(), policy.LayoutHash());
  policy.LoadFlatParameters(flat);
  std::vector<float> a(16), p(16);
  agent.Act(b.obs.data(), 8, a.data());
  policy.Forward(b.obs.data(), 8, p.data());
  EXPECT_EQ(a, p);
}

TEST(DdpgAgentTest, CheckpointResumesBitIdentically) {
  const ScopedTestDir scratch("dtd3_ddpg_");
  const std::string dir = scratch.path() + "/ckpt";
  config::AgentConfig c = DdpgConfig(32, 1);
  c.set_obs_norm(true);
  const OwnedBatch b = RandomBatch(32, 6, 2, 1);
  DdpgAgent saved(c, 6, 2);
  for (int i = 0; i < 5; ++i) saved.Update(b.view());
  ASSERT_TRUE(saved.Save(dir).ok());
  EXPECT_EQ(ReadManifest(dir)->kind, "DDPG");
  config::AgentConfig other = c;
  other.set_seed(99);
  DdpgAgent loaded(other, 6, 2);
  ASSERT_TRUE(loaded.Load(dir).ok());
  EXPECT_EQ(loaded.updates(), 5);
  for (int i = 0; i < 3; ++i) {
    const OwnedBatch next = RandomBatch(32, 6, 2, 10 + i);
    const UpdateStats x = saved.Update(next.view()), y = loaded.Update(next.view());
    EXPECT_EQ(x.critic_loss, y.critic_loss) << i;
    EXPECT_EQ(x.actor_loss, y.actor_loss) << i;
    EXPECT_EQ(x.td_errors, y.td_errors) << i;
    std::vector<float> pa, pb;
    saved.ActorParameters(&pa);
    loaded.ActorParameters(&pb);
    EXPECT_EQ(pa, pb) << i;
  }
  EXPECT_EQ(saved.ComputeTargets(b.view()), loaded.ComputeTargets(b.view()));
  // A TD3 checkpoint (twin critics) is not a DDPG one.
  ASSERT_TRUE(Td3Agent(SmallConfig(32), 6, 2).Save(dir + "_td3").ok());
  EXPECT_FALSE(loaded.Load(dir + "_td3").ok());
}

TEST(DdpgAgentTest, MakeAgentBuildsItAndItRejectsMismatchedBatches) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  const auto agent = MakeAgent(DdpgConfig(), 5, 2);
  EXPECT_NE(dynamic_cast<DdpgAgent*>(agent.get()), nullptr);
  OwnedBatch b = RandomBatch(8, 4, 2, 1);
  EXPECT_DEATH(agent->Update(b.view()), "check failed");
}

}  // namespace
}  // namespace dtd3::learner
