// The learner's agents with agent.network SET_ENCODER (common/nn/network.h):
// slot-permutation invariance of the actor and the critics, the transfer of
// the actor to nn::PolicyNetwork, checkpoints and their manifests.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/nn/policy.h"
#include "common/nn/set_encoder_test_util.h"
#include "idl/config.pb.h"
#include "learner/agent.h"
#include "learner/agent_factory.h"
#include "learner/checkpoint.h"
#include "learner/ddpg_agent.h"
#include "learner/dynamic_td3_agent.h"
#include "learner/sac_agent.h"
#include "learner/td3_agent.h"
#include "learner/test_util.h"

namespace dtd3::learner {
namespace {

namespace fs = std::filesystem;
using nn::testing::EncoderStateDim;
using nn::testing::PermutedStates;
using nn::testing::RandomEncoderStates;
using testing::OwnedBatch;
using testing::ScopedTestDir;
using testing::SmallConfig;

constexpr int kAct = 2;

config::AgentConfig EncoderConfig(config::AgentConfig::Kind kind, int hidden = 48, uint64_t seed = 1) {
  config::AgentConfig c = SmallConfig(hidden, seed);
  c.set_kind(kind);
  c.set_network(config::AgentConfig::SET_ENCODER);
  c.set_obs_norm(true);  // the global features are read normalised
  c.set_policy_delay(1);  // every update moves the actor too
  return c;
}

OwnedBatch EncoderBatch(int size, bool fused, uint32_t seed) {
  OwnedBatch b = testing::RandomBatch(size, EncoderStateDim(fused), kAct, seed);
  b.obs = RandomEncoderStates(size, fused, seed + 100);
  b.next_obs = RandomEncoderStates(size, fused, seed + 200);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (float& c : b.cost) c = unit(rng);
  return b;
}

template <typename A>
std::vector<float> Actions(const A& agent, const std::vector<float>& obs) {
  const int n = static_cast<int>(obs.size()) / agent.obs_dim();
  std::vector<float> a(static_cast<size_t>(n) * kAct);
  agent.Act(obs.data(), n, a.data());
  return a;
}

void ExpectNear(const std::vector<float>& a, const std::vector<float>& b, float tol, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  float worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  EXPECT_LE(worst, tol) << what;
}

// Trained a little, so weights and statistics are not the initial ones.
template <typename A>
void Train(A* agent, bool fused, int updates = 4) {
  for (int i = 0; i < updates; ++i) agent->Update(EncoderBatch(32, fused, 10 + i).view());
}

struct Probe {
  std::vector<float> states, permuted, actions;
};

Probe MakeProbe(bool fused, int n = 48) {
  Probe p;
  p.states = RandomEncoderStates(n, fused, 31);
  p.permuted = PermutedStates(p.states, fused, 32);
  std::mt19937 rng(33);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  p.actions.resize(static_cast<size_t>(n) * kAct);
  for (float& a : p.actions) a = u(rng);
  return p;
}

// ------------------------------------------------ permutation invariance

TEST(SetEncoderAgentTest, Td3ActorAndBothCriticsAreInvariantToSlotPermutations) {
  for (bool fused : {false, true}) {
    SCOPED_TRACE(fused ? "87 values" : "72 values");
    Td3Agent agent(EncoderConfig(config::AgentConfig::TD3), EncoderStateDim(fused), kAct);
    Train(&agent, fused);
    const Probe p = MakeProbe(fused);
    const int n = static_cast<int>(p.actions.size()) / kAct;
    ExpectNear(Actions(agent, p.permuted), Actions(agent, p.states), 1e-5f, "actions");
    std::vector<float> q1(n), q2(n), r1(n), r2(n);
    agent.QValues(p.states.data(), p.actions.data(), n, q1.data(), q2.data());
    agent.QValues(p.permuted.data(), p.actions.data(), n, r1.data(), r2.data());
    ExpectNear(r1, q1, 1e-5f, "Q1");
    ExpectNear(r2, q2, 1e-5f, "Q2");
    EXPECT_NE(q1, q2);  // two critics, not one
  }
}

TEST(SetEncoderAgentTest, DynamicTd3TaskAndCostCriticsAreInvariantToSlotPermutations) {
  config::AgentConfig c = EncoderConfig(config::AgentConfig::DYNAMIC_TD3);
  DynamicTd3Agent agent(c, EncoderStateDim(true), kAct);
  Train(&agent, true);
  const Probe p = MakeProbe(true);
  const int n = static_cast<int>(p.actions.size()) / kAct;
  ExpectNear(Actions(agent, p.permuted), Actions(agent, p.states), 1e-5f, "actions");
  std::vector<float> v[8];
  for (auto& x : v) x.resize(n);
  agent.QValues(p.states.data(), p.actions.data(), n, v[0].data(), v[1].data(), v[2].data(), v[3].data());
  agent.QValues(p.permuted.data(), p.actions.data(), n, v[4].data(), v[5].data(), v[6].data(), v[7].data());
  const char* names[] = {"task Q1", "task Q2", "cost Q1", "cost Q2"};
  for (int i = 0; i < 4; ++i) ExpectNear(v[4 + i], v[i], 1e-5f, names[i]);
}

TEST(SetEncoderAgentTest, SacActorAndBothCriticsAreInvariantToSlotPermutations) {
  for (bool fused : {false, true}) {
    SCOPED_TRACE(fused ? "87 values" : "72 values");
    SacAgent agent(EncoderConfig(config::AgentConfig::SAC), EncoderStateDim(fused), kAct);
    Train(&agent, fused);
    const Probe p = MakeProbe(fused);
    const int n = static_cast<int>(p.actions.size()) / kAct;
    ExpectNear(Actions(agent, p.permuted), Actions(agent, p.states), 1e-5f, "actions");
    std::vector<float> normals(p.actions.size(), 0.7f), a1(p.actions.size()), a2(p.actions.size()), l1(n), l2(n);
    agent.SampleActions(p.states.data(), n, normals.data(), a1.data(), l1.data());
    agent.SampleActions(p.permuted.data(), n, normals.data(), a2.data(), l2.data());
    ExpectNear(a2, a1, 1e-5f, "sampled actions");
    ExpectNear(l2, l1, 1e-4f, "log pi");
    std::vector<float> q1(n), q2(n), r1(n), r2(n);
    agent.QValues(p.states.data(), p.actions.data(), n, q1.data(), q2.data());
    agent.QValues(p.permuted.data(), p.actions.data(), n, r1.data(), r2.data());
    ExpectNear(r1, q1, 1e-5f, "Q1");
    ExpectNear(r2, q2, 1e-5f, "Q2");
  }
}

TEST(SetEncoderAgentTest, TheUpdateIsInvariantToSlotPermutationsOfTheBatch) {
  // Two agents from one seed, one trained on the batches, the other on the
  // same batches with every state's slots permuted (s and s' alike): the
  // updates (losses, TD errors) and the resulting policies agree.
  for (auto kind : {config::AgentConfig::TD3, config::AgentConfig::DDPG}) {
    SCOPED_TRACE(config::AgentConfig::Kind_Name(kind));
    const config::AgentConfig c = EncoderConfig(kind);
    std::unique_ptr<Agent> a = MakeAgent(c, EncoderStateDim(false), kAct);
    std::unique_ptr<Agent> b = MakeAgent(c, EncoderStateDim(false), kAct);
    for (int i = 0; i < 3; ++i) {
      const OwnedBatch batch = EncoderBatch(32, false, 40 + i);
      OwnedBatch permuted = batch;
      permuted.obs = PermutedStates(batch.obs, false, 50 + i);
      permuted.next_obs = PermutedStates(batch.next_obs, false, 60 + i);
      const UpdateStats sa = a->Update(batch.view()), sb = b->Update(permuted.view());
      EXPECT_NEAR(sb.critic_loss, sa.critic_loss, 1e-4f * (1 + std::abs(sa.critic_loss))) << i;
      EXPECT_NEAR(sb.actor_loss, sa.actor_loss, 1e-4f * (1 + std::abs(sa.actor_loss))) << i;
      ExpectNear(sb.td_errors, sa.td_errors, 1e-4f, "td errors");
    }
    const Probe p = MakeProbe(false);
    ExpectNear(Actions(*b, p.states), Actions(*a, p.states), 1e-4f, "policies after training");
  }
}

// --------------------------------------------------------- policy transfer

TEST(SetEncoderAgentTest, ActorParametersLoadIntoAnEncoderPolicyNetwork) {
  for (bool fused : {false, true}) {
    SCOPED_TRACE(fused ? "87 values" : "72 values");
    const int dim = EncoderStateDim(fused);
    Td3Agent agent(EncoderConfig(config::AgentConfig::TD3), dim, kAct);
    Train(&agent, fused);
    std::vector<float> flat;
    agent.ActorParameters(&flat);
    nn::PolicyNetwork policy(dim, kAct, 48, 0, nn::PolicyHead::kDeterministic, nn::NetworkKind::kSetEncoder);
    ASSERT_EQ(policy.LayoutHash(), agent.PolicyLayoutHash());
    ASSERT_EQ(policy.num_parameters(), flat.size());
    policy.LoadFlatParameters(flat);
    EXPECT_EQ(policy.FlatParameters(), flat);
    const std::vector<float> probe = RandomEncoderStates(40, fused, 11);
    std::vector<float> from_policy(40 * kAct);
    policy.Forward(probe.data(), 40, from_policy.data());
    ExpectNear(from_policy, Actions(agent, probe), 1e-5f, "PolicyNetwork vs Act");
    // The actor's gate compares layout hashes: an MLP policy of the same
    // shape refuses these weights, and an encoder policy an MLP agent's.
    EXPECT_NE(nn::PolicyNetwork(dim, kAct, 48).LayoutHash(), agent.PolicyLayoutHash());
    config::AgentConfig mlp = EncoderConfig(config::AgentConfig::TD3);
    mlp.set_network(config::AgentConfig::MLP);
    EXPECT_NE(Td3Agent(mlp, dim, kAct).PolicyLayoutHash(), policy.LayoutHash());
  }
}

TEST(SetEncoderAgentTest, SacActorParametersLoadIntoAGaussianEncoderPolicyNetwork) {
  SacAgent agent(EncoderConfig(config::AgentConfig::SAC), EncoderStateDim(true), kAct);
  Train(&agent, true);
  std::vector<float> flat;
  agent.ActorParameters(&flat);
  nn::PolicyNetwork policy(EncoderStateDim(true), kAct, 48, 0, nn::PolicyHead::kGaussian,
                           nn::NetworkKind::kSetEncoder);
  ASSERT_EQ(policy.LayoutHash(), agent.PolicyLayoutHash());
  policy.LoadFlatParameters(flat);
  const std::vector<float> probe = RandomEncoderStates(40, true, 12);
  std::vector<float> from_policy(40 * kAct), normals(40 * kAct, -0.4f), sampled(40 * kAct), agent_sampled(40 * kAct),
      log_probs(40);
  policy.Forward(probe.data(), 40, from_policy.data());
  ExpectNear(from_policy, Actions(agent, probe), 1e-5f, "PolicyNetwork vs Act");
  policy.Sample(probe.data(), 40, normals.data(), sampled.data());
  agent.SampleActions(probe.data(), 40, normals.data(), agent_sampled.data(), log_probs.data());
  ExpectNear(sampled, agent_sampled, 1e-5f, "Sample vs SampleActions");
}

TEST(SetEncoderAgentTest, EveryKindRejectsAStateTheEncoderCannotRead) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  for (auto kind : {config::AgentConfig::TD3, config::AgentConfig::DDPG, config::AgentConfig::SAC,
                    config::AgentConfig::DYNAMIC_TD3, config::AgentConfig::TD3_EE}) {
    EXPECT_DEATH(MakeAgent(EncoderConfig(kind), 29, kAct),
                 "agent.network SET_ENCODER takes the EGOCENTRIC state \\(72 values, 87 with perception.pag_kf\\), "
                 "not obs_dim 29")
        << config::AgentConfig::Kind_Name(kind);
    EXPECT_NE(MakeAgent(EncoderConfig(kind), 72, kAct), nullptr) << config::AgentConfig::Kind_Name(kind);
  }
}

// ------------------------------------------------------------ checkpoints

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::trunc) << text; }

// The manifest with the line of `key` replaced by `line` ("" drops it).
void EditManifest(const std::string& dir, const std::string& key, const std::string& line) {
  std::istringstream in(ReadText(dir + "/manifest.txt"));
  std::string out, l;
  bool found = false;
  while (std::getline(in, l)) {
    if (l.rfind(key + " ", 0) == 0) {
      found = true;
      if (!line.empty()) out += line + "\n";
    } else {
      out += l + "\n";
    }
  }
  ASSERT_TRUE(found) << key;
  WriteText(dir + "/manifest.txt", out);
}

std::string LoadPolicyError(const std::string& dir) { return LoadPolicyFromCheckpoint(dir).status().message(); }

TEST(SetEncoderAgentTest, CheckpointRoundTripRestoresTheEncoderAgent) {
  const ScopedTestDir scratch("dtd3_enc_");
  const std::string dir = scratch.path() + "/ckpt";
  const int dim = EncoderStateDim(true);
  Td3Agent saved(EncoderConfig(config::AgentConfig::TD3), dim, kAct);
  Train(&saved, true);
  ASSERT_TRUE(saved.Save(dir).ok());
  const CheckpointManifest m = ReadManifest(dir).value();
  EXPECT_EQ(m.network, nn::NetworkKind::kSetEncoder);
  EXPECT_NE(ReadText(dir + "/manifest.txt").find("\nnetwork set_encoder\n"), std::string::npos);

  Td3Agent loaded(EncoderConfig(config::AgentConfig::TD3, 48, /*seed=*/99), dim, kAct);
  ASSERT_TRUE(loaded.Load(dir).ok());
  const Probe p = MakeProbe(true);
  const int n = static_cast<int>(p.actions.size()) / kAct;
  EXPECT_EQ(Actions(loaded, p.states), Actions(saved, p.states));  // bit-exact
  std::vector<float> q1(n), q2(n), r1(n), r2(n);
  saved.QValues(p.states.data(), p.actions.data(), n, q1.data(), q2.data());
  loaded.QValues(p.states.data(), p.actions.data(), n, r1.data(), r2.data());
  EXPECT_EQ(r1, q1);
  EXPECT_EQ(r2, q2);
  // Targets, optimisers, statistics and the generator came back too.
  for (int i = 0; i < 2; ++i) {
    const OwnedBatch b = EncoderBatch(32, true, 70 + i);
    const UpdateStats a = saved.Update(b.view()), c = loaded.Update(b.view());
    EXPECT_EQ(a.critic_loss, c.critic_loss) << i;
    EXPECT_EQ(a.actor_loss, c.actor_loss) << i;
    EXPECT_EQ(a.td_errors, c.td_errors) << i;
  }
  EXPECT_EQ(Actions(loaded, p.states), Actions(saved, p.states));

  // The evaluation loader builds the encoder policy from the manifest.
  ASSERT_TRUE(saved.Save(dir).ok());
  const std::unique_ptr<nn::PolicyNetwork> policy = LoadPolicyFromCheckpoint(dir).value();
  EXPECT_EQ(policy->network(), nn::NetworkKind::kSetEncoder);
  EXPECT_EQ(policy->obs_dim(), dim);
  std::vector<float> eval(p.states.size() / dim * kAct);
  policy->Forward(p.states.data(), n, eval.data());
  ExpectNear(eval, Actions(saved, p.states), 1e-5f, "eval policy vs Act");

  // An MLP agent refuses the checkpoint by name.
  config::AgentConfig mlp = EncoderConfig(config::AgentConfig::TD3);
  mlp.set_network(config::AgentConfig::MLP);
  Td3Agent other(mlp, dim, kAct);
  {
    const util::Status st = other.Load(dir);
    ASSERT_FALSE(st.ok()) << "an MLP agent loaded a set-encoder checkpoint";
    EXPECT_NE(st.message().find("network (set_encoder) does not match the agent (mlp)"), std::string::npos) << st;
  }
}

TEST(SetEncoderAgentTest, SacCheckpointRoundTripRestoresTheEncoderAgent) {
  const ScopedTestDir scratch("dtd3_enc_");
  const std::string dir = scratch.path() + "/ckpt";
  SacAgent saved(EncoderConfig(config::AgentConfig::SAC), 72, kAct);
  Train(&saved, false);
  ASSERT_TRUE(saved.Save(dir).ok());
  EXPECT_EQ(ReadManifest(dir)->network, nn::NetworkKind::kSetEncoder);
  SacAgent loaded(EncoderConfig(config::AgentConfig::SAC, 48, /*seed=*/5), 72, kAct);
  ASSERT_TRUE(loaded.Load(dir).ok());
  const OwnedBatch b = EncoderBatch(32, false, 80);
  EXPECT_EQ(saved.Update(b.view()).critic_loss, loaded.Update(b.view()).critic_loss);
  const Probe p = MakeProbe(false);
  EXPECT_EQ(Actions(loaded, p.states), Actions(saved, p.states));
  EXPECT_EQ(LoadPolicyFromCheckpoint(dir).value()->head(), nn::PolicyHead::kGaussian);
  EXPECT_EQ(LoadPolicyFromCheckpoint(dir).value()->network(), nn::NetworkKind::kSetEncoder);
}

TEST(SetEncoderAgentTest, AManifestWithoutANetworkIsAnMlpCheckpoint) {
  const ScopedTestDir scratch("dtd3_enc_");
  const std::string dir = scratch.path() + "/ckpt";
  config::AgentConfig mlp = SmallConfig(24);
  Td3Agent saved(mlp, 72, kAct);
  saved.Update(EncoderBatch(32, false, 1).view());
  ASSERT_TRUE(saved.Save(dir).ok());
  EXPECT_NE(ReadText(dir + "/manifest.txt").find("\nnetwork mlp\n"), std::string::npos);
  EditManifest(dir, "network", "");  // as a build before the set encoder wrote it
  EXPECT_EQ(ReadManifest(dir)->network, nn::NetworkKind::kMlp);
  Td3Agent loaded(mlp, 72, kAct);
  EXPECT_TRUE(loaded.Load(dir).ok());
  const std::unique_ptr<nn::PolicyNetwork> policy = LoadPolicyFromCheckpoint(dir).value();
  EXPECT_EQ(policy->network(), nn::NetworkKind::kMlp);
  const std::vector<float> probe = RandomEncoderStates(8, false, 2);
  std::vector<float> a(8 * kAct);
  policy->Forward(probe.data(), 8, a.data());
  EXPECT_EQ(a, Actions(saved, probe));
  // An encoder agent refuses it.
  Td3Agent encoder(EncoderConfig(config::AgentConfig::TD3, 24), 72, kAct);
  EXPECT_FALSE(encoder.Load(dir).ok());
}

TEST(SetEncoderAgentTest, TheEvaluationLoaderRejectsAPolicyOfTheOtherNetwork) {
  const ScopedTestDir scratch("dtd3_enc_");
  const std::string enc_dir = scratch.path() + "/enc", mlp_dir = scratch.path() + "/mlp";
  Td3Agent enc(EncoderConfig(config::AgentConfig::TD3, 24), 72, kAct);
  ASSERT_TRUE(enc.Save(enc_dir).ok());
  config::AgentConfig mlp = SmallConfig(24);
  Td3Agent plain(mlp, 72, kAct);
  ASSERT_TRUE(plain.Save(mlp_dir).ok());
  ASSERT_EQ(LoadPolicyError(enc_dir), "");
  ASSERT_EQ(LoadPolicyError(mlp_dir), "");

  // MLP weights under a manifest that says set_encoder (and the reverse):
  // the file does not have the other network's size.
  EditManifest(mlp_dir, "network", "network set_encoder");
  EXPECT_NE(LoadPolicyError(mlp_dir).find("policy.f32 holds"), std::string::npos) << LoadPolicyError(mlp_dir);
  EditManifest(enc_dir, "network", "network mlp");
  EXPECT_NE(LoadPolicyError(enc_dir).find("policy.f32 holds"), std::string::npos) << LoadPolicyError(enc_dir);
  // An encoder checkpoint that claims an MLP's layout hash: refused by the hash.
  EditManifest(enc_dir, "network", "network set_encoder");
  EditManifest(enc_dir, "policy_layout_hash", "policy_layout_hash " + std::to_string(plain.PolicyLayoutHash()));
  EXPECT_NE(LoadPolicyError(enc_dir).find("policy_layout_hash (" + std::to_string(plain.PolicyLayoutHash()) +
                                          ") does not match this build's PolicyNetwork"),
            std::string::npos)
      << LoadPolicyError(enc_dir);
  EditManifest(enc_dir, "network", "network transformer");
  EXPECT_NE(LoadPolicyError(enc_dir).find("network (transformer) is not mlp or set_encoder"), std::string::npos)
      << LoadPolicyError(enc_dir);
}

}  // namespace
}  // namespace dtd3::learner
