// TD3-EE is Td3Agent with the entropy bonus (learner/entropy_bonus.h) in
// its targets; these tests check what the bonus changes.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "idl/config.pb.h"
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

config::AgentConfig EeConfig(int hidden = 32, uint64_t seed = 1) {
  config::AgentConfig c = SmallConfig(hidden, seed);
  c.set_kind(config::AgentConfig::TD3_EE);
  return c;
}

TEST(Td3EeAgentTest, LearnsToReachTheOriginOfAPointMass) {
  config::AgentConfig c = EeConfig(/*hidden=*/64, /*seed=*/3);
  c.set_actor_lr(1e-3);
  c.set_critic_lr(1e-3);
  c.set_gamma(0.9);
  c.mutable_entropy_explorer()->set_beta0(0.1);
  c.mutable_entropy_explorer()->set_decay(1e-3);  // faded by the end of the short run
  Td3Agent agent(c, 2, 2);
  double first_beta = -1, last_beta = -1;
  TrainOnPointMass(&agent, /*steps=*/5000, /*warmup=*/500, /*noise=*/0.3f, /*seed=*/7, [&](const UpdateStats& s) {
    const double* beta = s.metrics.Find("ee_beta");
    ASSERT_NE(beta, nullptr);
    if (first_beta < 0) first_beta = *beta;
    last_beta = *beta;
  });
  EXPECT_LT(EvaluateFinalDistance(agent), 0.05f);
  EXPECT_DOUBLE_EQ(first_beta, 0.1);
  EXPECT_NEAR(last_beta, 0.1 * std::pow(1 - 1e-3, 4499), 1e-9);
}

TEST(Td3EeAgentTest, TargetIsTd3sPlusBetaTimesALargerBonusForNovelNextStates) {
  // Same seed: TD3 and TD3-EE draw the same target noise, so the targets
  // differ by beta0 * b exactly, and b is largest for the isolated s'.
  config::AgentConfig ee = EeConfig();
  ee.mutable_entropy_explorer()->set_beta0(0.5);
  Td3Agent plain(SmallConfig(), 5, 2), explorer(ee, 5, 2);
  OwnedBatch b = RandomBatch(32, 5, 2, 6);
  for (int i = 0; i < 32 * 5; ++i) b.next_obs[i] *= 0.1f;
  for (int c = 0; c < 5; ++c) b.next_obs[7 * 5 + c] = 4.0f;
  const std::vector<float> y0 = plain.ComputeTargets(b.view()), y1 = explorer.ComputeTargets(b.view());
  int argmax = 0;
  for (int i = 0; i < 32; ++i) {
    EXPECT_GT(y1[i], y0[i] - 1e-6f) << i;  // the bonus is >= 0
    if (y1[i] - y0[i] > y1[argmax] - y0[argmax]) argmax = i;
  }
  EXPECT_EQ(argmax, 7);
  EXPECT_GT(y1[7] - y0[7], 0.5f);  // log(1 + ~8.9) / std 1 ~ 2.3, times 0.5
}

TEST(Td3EeAgentTest, CheckpointResumesBitIdenticallyIncludingTheBonusStatistics) {
  const ScopedTestDir scratch("dtd3_ee_");
  const std::string dir = scratch.path() + "/ckpt";
  config::AgentConfig c = EeConfig(32, 1);
  c.set_obs_norm(true);
  Td3Agent saved(c, 6, 2);
  for (int i = 0; i < 5; ++i) saved.Update(RandomBatch(32, 6, 2, i).view());
  ASSERT_TRUE(saved.Save(dir).ok());
  EXPECT_EQ(ReadManifest(dir)->kind, "TD3_EE");
  config::AgentConfig other = c;
  other.set_seed(99);
  Td3Agent loaded(other, 6, 2);
  EXPECT_FALSE(loaded.Load(dir + "_missing").ok());
  ASSERT_TRUE(loaded.Load(dir).ok());
  for (int i = 0; i < 3; ++i) {
    const OwnedBatch next = RandomBatch(32, 6, 2, 10 + i);
    const UpdateStats x = saved.Update(next.view()), y = loaded.Update(next.view());
    EXPECT_EQ(x.critic_loss, y.critic_loss) << i;
    EXPECT_EQ(x.td_errors, y.td_errors) << i;
    ASSERT_NE(x.metrics.Find("ee_bonus"), nullptr);
    EXPECT_EQ(*x.metrics.Find("ee_bonus"), *y.metrics.Find("ee_bonus")) << i;
    EXPECT_EQ(*x.metrics.Find("ee_beta"), *y.metrics.Find("ee_beta")) << i;
  }
  // A plain TD3 checkpoint is not a TD3-EE one.
  ASSERT_TRUE(Td3Agent(SmallConfig(32), 6, 2).Save(dir + "_td3").ok());
  EXPECT_FALSE(loaded.Load(dir + "_td3").ok());
}

}  // namespace
}  // namespace dtd3::learner
