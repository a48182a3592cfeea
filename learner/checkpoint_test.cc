#include "learner/checkpoint.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <tuple>
#include <vector>

#include "common/nn/policy.h"
#include "idl/config.pb.h"
#include "learner/td3_agent.h"
#include "learner/test_util.h"

namespace dtd3::learner {
namespace {

using testing::ScopedTestDir;

namespace fs = std::filesystem;
using testing::OwnedBatch;
using testing::RandomBatch;
using testing::SmallConfig;

struct Snapshot {
  std::vector<float> actor, actions, q1, q2;
  bool operator==(const Snapshot& o) const {
    return actor == o.actor && actions == o.actions && q1 == o.q1 && q2 == o.q2;
  }
};

Snapshot Take(const Td3Agent& agent, const OwnedBatch& probe) {
  Snapshot s;
  agent.ActorParameters(&s.actor);
  s.actions.resize(probe.act.size());
  agent.Act(probe.obs.data(), probe.size, s.actions.data());
  s.q1.resize(probe.size);
  s.q2.resize(probe.size);
  agent.QValues(probe.obs.data(), probe.act.data(), probe.size, s.q1.data(), s.q2.data());
  return s;
}

TEST(CheckpointTest, RoundTripRestoresNetworksAndTheNextUpdates) {
  const ScopedTestDir scratch("dtd3_ckpt_");
  const std::string dir = scratch.path() + "/ckpt";
  const OwnedBatch b = RandomBatch(32, 6, 2, 1), probe = RandomBatch(16, 6, 2, 2);
  Td3Agent saved(SmallConfig(32, /*seed=*/1), 6, 2);
  for (int i = 0; i < 5; ++i) saved.Update(b.view());  // Adam moments, odd count
  ASSERT_TRUE(saved.Save(dir).ok());

  Td3Agent loaded(SmallConfig(32, /*seed=*/99), 6, 2);
  ASSERT_FALSE(Take(loaded, probe) == Take(saved, probe));  // Load has work to do
  ASSERT_TRUE(loaded.Load(dir).ok());
  EXPECT_EQ(loaded.updates(), 5);
  EXPECT_TRUE(Take(loaded, probe) == Take(saved, probe));

  // The next updates (critic-only, then critic + actor + targets) match
  // bit for bit: optimizer state, target networks and the target-noise
  // generator all came back.
  for (int i = 0; i < 3; ++i) {
    const OwnedBatch next = RandomBatch(32, 6, 2, 10 + i);
    const UpdateStats a = saved.Update(next.view()), c = loaded.Update(next.view());
    EXPECT_EQ(a.critic_loss, c.critic_loss) << i;
    EXPECT_EQ(a.actor_loss, c.actor_loss) << i;
    EXPECT_EQ(a.td_errors, c.td_errors) << i;
    EXPECT_TRUE(Take(loaded, probe) == Take(saved, probe)) << i;
  }
  EXPECT_EQ(saved.ComputeTargets(b.view()), loaded.ComputeTargets(b.view()));
}

TEST(CheckpointTest, EvaluationLoaderReturnsTheActor) {
  const ScopedTestDir scratch("dtd3_ckpt_");
  const std::string dir = scratch.path() + "/ckpt";
  const OwnedBatch b = RandomBatch(32, 6, 2, 3), probe = RandomBatch(16, 6, 2, 4);
  Td3Agent agent(SmallConfig(24), 6, 2);
  agent.Update(b.view());
  ASSERT_TRUE(agent.Save(dir).ok());
  const std::unique_ptr<nn::PolicyNetwork> policy = LoadPolicyFromCheckpoint(dir).value();
  EXPECT_EQ(policy->obs_dim(), 6);
  EXPECT_EQ(policy->act_dim(), 2);
  EXPECT_EQ(policy->hidden(), 24);
  std::vector<float> expected(32), actual(32);
  agent.Act(probe.obs.data(), 16, expected.data());
  policy->Forward(probe.obs.data(), 16, actual.data());
  EXPECT_EQ(actual, expected);
  const CheckpointManifest m = ReadManifest(dir).value();
  EXPECT_EQ(m.kind, "TD3");
  EXPECT_EQ(m.updates, 1);
  EXPECT_TRUE(fs::exists(dir + "/agent_config.textproto"));
}

// Observation statistics travel with the policy: after training on states
// far from N(0, 1), a checkpoint round trip restores them (the loaded agent
// acts and updates exactly like the saved one), and the policy that
// `dtd3 eval` loads from the checkpoint and the one an actor builds from the
// broadcast weights both normalise exactly as the learner does.
TEST(CheckpointTest, ObservationStatisticsSurviveARoundTripAndReachActorAndEval) {
  const ScopedTestDir scratch("dtd3_ckpt_");
  const std::string dir = scratch.path() + "/ckpt";
  config::AgentConfig c = SmallConfig(32, /*seed=*/1);
  c.set_obs_norm(true);
  OwnedBatch b = RandomBatch(32, 6, 2, 1), probe = RandomBatch(16, 6, 2, 2);
  for (OwnedBatch* x : {&b, &probe}) {
    for (size_t i = 0; i < x->obs.size(); ++i) x->obs[i] = 40.0f + 8.0f * x->obs[i] * (1 + i % 6);
    for (size_t i = 0; i < x->next_obs.size(); ++i) x->next_obs[i] = 40.0f + 8.0f * x->next_obs[i] * (1 + i % 6);
  }
  Td3Agent saved(c, 6, 2);
  for (int i = 0; i < 5; ++i) saved.Update(b.view());
  std::vector<float> flat;
  saved.ActorParameters(&flat);
  ASSERT_NEAR(flat[0], 40.0f, 8.0f);  // the statistics lead the flat vector: mean ~40, not 0
  ASSERT_TRUE(saved.Save(dir).ok());

  Td3Agent loaded(SmallConfig(32, /*seed=*/99), 6, 2);
  ASSERT_TRUE(loaded.Load(dir).ok());
  EXPECT_TRUE(Take(loaded, probe) == Take(saved, probe));
  saved.Update(b.view());
  loaded.Update(b.view());
  EXPECT_TRUE(Take(loaded, probe) == Take(saved, probe));  // the statistics go on from the same state

  Td3Agent reference(c, 6, 2);
  for (int i = 0; i < 5; ++i) reference.Update(b.view());
  std::vector<float> learner_actions(probe.act.size()), eval_actions(probe.act.size()), actor_actions(probe.act.size());
  reference.Act(probe.obs.data(), probe.size, learner_actions.data());
  LoadPolicyFromCheckpoint(dir).value()->Forward(probe.obs.data(), probe.size, eval_actions.data());
  nn::PolicyNetwork actor(6, 2, 32);
  actor.LoadFlatParameters(flat);
  actor.Forward(probe.obs.data(), probe.size, actor_actions.data());
  EXPECT_EQ(eval_actions, learner_actions);
  EXPECT_EQ(actor_actions, learner_actions);
}

TEST(CheckpointTest, SaveReplacesAnOlderCheckpointAndLeavesNoTemporaries) {
  const ScopedTestDir scratch("dtd3_ckpt_");
  const std::string dir = scratch.path() + "/ckpt";
  const OwnedBatch b = RandomBatch(32, 6, 2, 5);
  Td3Agent agent(SmallConfig(), 6, 2);
  ASSERT_TRUE(agent.Save(dir).ok());
  agent.Update(b.view());
  ASSERT_TRUE(agent.Save(dir).ok());
  EXPECT_EQ(ReadManifest(dir)->updates, 1);
  std::vector<float> flat;
  agent.ActorParameters(&flat);
  EXPECT_EQ(LoadPolicyFromCheckpoint(dir).value()->FlatParameters(), flat);
  EXPECT_FALSE(fs::exists(dir + ".tmp"));
  EXPECT_FALSE(fs::exists(dir + ".old"));
}

TEST(CheckpointTest, ReadersFallBackToTheOldCheckpointAfterACrashBetweenRenames) {
  const ScopedTestDir scratch("dtd3_ckpt_");
  const std::string dir = scratch.path() + "/ckpt";
  Td3Agent agent(SmallConfig(), 6, 2);
  ASSERT_TRUE(agent.Save(dir).ok());
  fs::rename(dir, dir + ".old");  // as if the process died mid-commit
  fs::create_directories(dir + ".tmp");
  Td3Agent loaded(SmallConfig(32, 7), 6, 2);
  EXPECT_TRUE(loaded.Load(dir).ok());
  EXPECT_TRUE(LoadPolicyFromCheckpoint(dir).ok());
  ASSERT_TRUE(agent.Save(dir).ok());  // the next save cleans up
  EXPECT_FALSE(fs::exists(dir + ".old"));
  EXPECT_FALSE(fs::exists(dir + ".tmp"));
}

TEST(CheckpointTest, RejectsMismatchesAndMissingCheckpoints) {
  const ScopedTestDir scratch("dtd3_ckpt_");
  const std::string dir = scratch.path() + "/ckpt";
  ASSERT_TRUE(Td3Agent(SmallConfig(32), 6, 2).Save(dir).ok());
  Td3Agent wider(SmallConfig(64), 6, 2);
  {
    const util::Status st = wider.Load(dir);
    ASSERT_FALSE(st.ok()) << "loaded a hidden=32 checkpoint into a hidden=64 agent";
    EXPECT_NE(st.message().find("hidden (32)"), std::string::npos) << st;
  }
  Td3Agent other_obs(SmallConfig(32), 7, 2);
  EXPECT_EQ(other_obs.Load(dir).code(), util::StatusCode::kFailedPrecondition);
  EXPECT_EQ(other_obs.Load(dir + "_missing").code(), util::StatusCode::kNotFound);
  EXPECT_EQ(LoadPolicyFromCheckpoint(dir + "_missing").status().code(), util::StatusCode::kNotFound);
  fs::resize_file(dir + "/policy.f32", 12);
  EXPECT_EQ(LoadPolicyFromCheckpoint(dir).status().code(), util::StatusCode::kDataLoss);
}

// A manifest is read whole and strictly: a value with trailing garbage, an
// unknown head or a missing key is DATA_LOSS naming the file and the key.
TEST(CheckpointTest, AMalformedManifestIsDataLossNamingTheKey) {
  const ScopedTestDir scratch("dtd3_ckpt_");
  const std::string dir = scratch.path() + "/ckpt";
  ASSERT_TRUE(Td3Agent(SmallConfig(32), 6, 2).Save(dir).ok());
  const std::string manifest = dir + "/manifest.txt";
  std::string text;
  {
    std::ifstream in(manifest);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    std::ofstream(manifest, std::ios::trunc) << t;
    return ReadManifest(dir).status();
  };
  for (const auto& [from, to, named] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"hidden 32", "hidden 32x", "hidden"},
           {"policy_head deterministic", "policy_head beta", "policy_head (beta)"},
           {"network mlp", "network transformer", "network (transformer)"},
           {"updates 0", "steps 0", "'updates'"}}) {
    const util::Status st = with(from, to);
    EXPECT_EQ(st.code(), util::StatusCode::kDataLoss) << from << " -> " << to << ": " << st;
    EXPECT_NE(st.message().find(named), std::string::npos) << st;
    EXPECT_NE(st.message().find(manifest), std::string::npos) << st;
  }
  EXPECT_TRUE(with("hidden 32", "hidden 32").ok());
}

// Found by fuzz_checkpoint (docs/FUZZING.md): a manifest claiming hidden
// 60000 made the loader build a 14 GB network before looking at
// policy.f32. The dimensions must now agree with the file first.
TEST(CheckpointTest, ManifestDimensionsMustAgreeWithThePolicyFileBeforeAnythingIsBuilt) {
  const ScopedTestDir scratch("dtd3_ckpt_");
  const std::string dir = scratch.path() + "/ckpt";
  ASSERT_TRUE(Td3Agent(SmallConfig(32), 6, 2).Save(dir).ok());
  CheckpointManifest m = ReadManifest(dir).value();
  m.hidden = 60000;
  ASSERT_TRUE(WriteManifest(dir, m).ok());
  {
    const auto loaded = LoadPolicyFromCheckpoint(dir);
    ASSERT_FALSE(loaded.ok()) << "loaded a manifest whose dimensions do not match policy.f32";
    EXPECT_EQ(loaded.status().code(), util::StatusCode::kDataLoss);
    EXPECT_NE(loaded.status().message().find("policy.f32 holds"), std::string::npos) << loaded.status();
  }
  m.hidden = 0;
  ASSERT_TRUE(WriteManifest(dir, m).ok());
  EXPECT_FALSE(LoadPolicyFromCheckpoint(dir).ok());
}

}  // namespace
}  // namespace dtd3::learner
