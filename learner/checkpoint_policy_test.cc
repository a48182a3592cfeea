#include "learner/checkpoint_policy.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

#include "common/config/config.h"
#include "common/env/types.h"
#include "common/env/uav_env.h"
#include "learner/test_checkpoint.h"

namespace dtd3::learner {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("dtd3_checkpoint_policy_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  return dir.string();
}

TEST(CheckpointPolicyTest, AMissingCheckpointIsNotFoundNamingIt) {
  const util::StatusOr<CheckpointPolicy> p = CheckpointPolicy::Load("/nonexistent/ckpt");
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), util::StatusCode::kNotFound);
  EXPECT_NE(p.status().message().find("/nonexistent/ckpt"), std::string::npos) << p.status().message();
}

TEST(CheckpointPolicyTest, ARawPolicyActsAsItsNetwork) {
  const std::string dir = TempDir("raw");
  std::vector<float> obs;
  ASSERT_TRUE(WriteTestCheckpoint(dir, config::LoadConfig("", {}), 5, &obs).ok());
  util::StatusOr<CheckpointPolicy> p = CheckpointPolicy::Load(dir);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  config::Config cfg = config::LoadConfig("", {});
  ASSERT_TRUE(p->AdoptPolicyInput({}, &cfg).ok());
  util::StatusOr<std::unique_ptr<policy::BatchPolicy>> policy = p->MakePolicy(cfg, 4);
  ASSERT_TRUE(policy.ok()) << policy.status().ToString();
  EXPECT_EQ((*policy)->obs_dim(), env::kObsDimEgocentric);
  EXPECT_EQ((*policy)->name(), p->kind());
  const int n = kTestCheckpointBatch;
  std::vector<float> a(n * env::kActDim), b(n * env::kActDim);
  (*policy)->Act(obs.data(), n, a.data());
  p->network().Forward(obs.data(), n, b.data());
  EXPECT_EQ(a, b);
  // A configuration the policy does not fit is refused, naming both sizes.
  config::Config paper = config::LoadConfig("", {"env.observation=PAPER", "agent.network=MLP"});
  util::StatusOr<std::unique_ptr<policy::BatchPolicy>> wrong = p->MakePolicy(paper, 1);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("takes 72 inputs"), std::string::npos) << wrong.status().message();
  fs::remove_all(dir);
}

TEST(CheckpointPolicyTest, ItsPolicyInputIsAdoptedAndAContradictingSetRefused) {
  const std::string dir = TempDir("pag_kf");
  ASSERT_TRUE(WriteTestCheckpoint(dir, config::LoadConfig("", {"perception.pag_kf=true"}), 2).ok());
  util::StatusOr<CheckpointPolicy> p = CheckpointPolicy::Load(dir);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  config::Config cfg = config::LoadConfig("", {});
  util::StatusOr<std::vector<std::string>> notes = p->AdoptPolicyInput({}, &cfg);
  ASSERT_TRUE(notes.ok()) << notes.status().ToString();
  EXPECT_TRUE(cfg.perception().pag_kf());
  ASSERT_EQ(notes->size(), 1u);
  EXPECT_NE((*notes)[0].find("perception.pag_kf true"), std::string::npos) << (*notes)[0];
  util::StatusOr<std::unique_ptr<policy::BatchPolicy>> policy = p->MakePolicy(cfg, 2);
  ASSERT_TRUE(policy.ok()) << policy.status().ToString();
  EXPECT_EQ((*policy)->obs_dim(), env::kObsDimEgocentric);  // raw observations in, the front end inside
  EXPECT_EQ(p->network().obs_dim(), env::kObsDimEgocentric + 15);

  config::Config contradicting = config::LoadConfig("", {"perception.pag_kf=false"});
  util::StatusOr<std::vector<std::string>> refused = p->AdoptPolicyInput({"perception.pag_kf=false"}, &contradicting);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), util::StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("perception.pag_kf"), std::string::npos) << refused.status().message();
  EXPECT_FALSE(contradicting.perception().pag_kf()) << "unchanged on refusal";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dtd3::learner
