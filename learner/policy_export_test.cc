#include "learner/policy_export.h"

#include <gtest/gtest.h>
#include <torch/script.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/config/config.h"
#include "common/env/rng.h"
#include "common/util/build_info.h"
#include "learner/test_checkpoint.h"

namespace dtd3::learner {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Case {
  const char* name;
  std::vector<std::string> settings;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class PolicyExportTest : public ::testing::TestWithParam<Case> {};

// The exported module computes the checkpoint's actions, for each network
// and head, with the normaliser inside.
TEST_P(PolicyExportTest, ExportedActionsEqualTheCheckpointsToOneInAHundredThousand) {
  const Case& c = GetParam();
  const fs::path root =
      fs::temp_directory_path() / ("dtd3_export_" + std::string(c.name) + "_" + std::to_string(getpid()));
  fs::remove_all(root);
  const config::Config trained = config::LoadConfig("", c.settings);
  std::vector<float> obs;
  ASSERT_TRUE(WriteTestCheckpoint((root / "checkpoint").string(), trained, 20, &obs).ok());
  util::StatusOr<CheckpointPolicy> ckpt = CheckpointPolicy::Load((root / "checkpoint").string());
  ASSERT_TRUE(ckpt.ok()) << ckpt.status().ToString();
  config::Config cfg = config::LoadConfig("", {});
  ASSERT_TRUE(ckpt->AdoptPolicyInput({}, &cfg).ok());
  const util::Status st = ExportPolicy(*ckpt, cfg, (root / "export").string());
  ASSERT_TRUE(st.ok()) << st.ToString();

  // The policy states: the raw observations, with random fused values when the state has them.
  const int n = kTestCheckpointBatch, d = ckpt->network().obs_dim(), raw = static_cast<int>(obs.size()) / n;
  std::vector<float> states(static_cast<size_t>(n) * d);
  env::Rng rng(3);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < d; ++k) {
      states[i * d + k] = k < raw ? obs[i * raw + k] : static_cast<float>(rng.Uniform(0.0, 1.0));
    }
  }
  std::vector<float> expected(n * 2);
  ckpt->network().Forward(states.data(), n, expected.data());

  torch::jit::Module module = torch::jit::load((root / "export" / "actor.pt").string());
  const torch::Tensor input = torch::from_blob(states.data(), {n, d}, torch::kFloat32);
  const torch::Tensor out = module.forward({input}).toTensor().contiguous();
  ASSERT_EQ(out.size(0), n);
  ASSERT_EQ(out.size(1), 2);
  const float* got = out.data_ptr<float>();
  float max_diff = 0;
  for (int k = 0; k < n * 2; ++k) max_diff = std::max(max_diff, std::abs(got[k] - expected[k]));
  EXPECT_LE(max_diff, 1e-5f) << c.name;

  const std::string manifest = Read(root / "export" / "manifest.json");
  EXPECT_NE(manifest.find("\"agent_kind\": \"" + ckpt->kind() + "\""), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("\"state_dim\": " + std::to_string(d)), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("\"training_commit\": \"" + std::string(util::BuildCommit()) + "\""), std::string::npos)
      << manifest;
  EXPECT_NE(manifest.find("\"ego_threat4_rel_vel_y\""), std::string::npos) << "every slot is named";
  EXPECT_TRUE(CheckExportFits(manifest, cfg).ok());
  fs::remove_all(root);
}

INSTANTIATE_TEST_SUITE_P(Networks, PolicyExportTest,
                         ::testing::Values(Case{"set_encoder", {}},
                                           Case{"mlp", {"agent.network=MLP", "agent.kind=TD3"}},
                                           Case{"sac", {"agent.kind=SAC"}},
                                           Case{"fused", {"perception.pag_kf=true", "agent.kind=TD3"}}),
                         [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

TEST(ExportManifestTest, AManifestOfAnotherLayoutIsRefusedNamingBoth) {
  const std::string manifest =
      "{\n  \"format\": \"dtd3-policy-export-1\",\n  \"observation_layout\": \"EGOCENTRIC\",\n  \"state_dim\": 72,\n"
      "  \"front_end\": \"none\"\n}\n";
  EXPECT_TRUE(CheckExportFits(manifest, config::LoadConfig("", {})).ok());
  const util::Status paper =
      CheckExportFits(manifest, config::LoadConfig("", {"env.observation=PAPER", "agent.network=MLP"}));
  ASSERT_FALSE(paper.ok());
  EXPECT_EQ(paper.code(), util::StatusCode::kFailedPrecondition);
  EXPECT_NE(paper.message().find("EGOCENTRIC"), std::string::npos) << paper.message();
  EXPECT_NE(paper.message().find("PAPER"), std::string::npos) << paper.message();
  const util::Status front_end = CheckExportFits(manifest, config::LoadConfig("", {"perception.pag_kf=true"}));
  ASSERT_FALSE(front_end.ok());
  EXPECT_NE(front_end.message().find("pag_kf"), std::string::npos) << front_end.message();
  const util::Status format = CheckExportFits("{\"format\": \"other\"}", config::LoadConfig("", {}));
  ASSERT_FALSE(format.ok());
  EXPECT_NE(format.message().find("other"), std::string::npos);
}

}  // namespace
}  // namespace dtd3::learner
