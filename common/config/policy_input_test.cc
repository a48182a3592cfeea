#include "common/config/policy_input.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/config/config.h"

namespace dtd3::config {
namespace {

Config With(const std::vector<std::string>& overrides) { return LoadConfig("", overrides); }

std::vector<std::string> Fields(const std::vector<InputDifference>& diffs) {
  std::vector<std::string> out;
  for (const InputDifference& d : diffs) out.push_back(d.field);
  return out;
}

// The two same-size cases a size check cannot see: PAG-KF on with ATREM off
// against the reverse gives the policy a state of the same length.
TEST(PolicyInputTest, SeesTheSameSizeSwapOfTheTwoFrontEndParts) {
  const Config kf = With({"perception.pag_kf=true"});
  const Config atrem = With({"perception.atrem=true", "perception.atrem_init=/some/model"});
  const std::vector<InputDifference> d = DiffPolicyInput(kf, atrem);
  EXPECT_EQ(Fields(d), (std::vector<std::string>{"perception.pag_kf", "perception.atrem"}));
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].saved, "true");
  EXPECT_EQ(d[0].given, "false");
}

TEST(PolicyInputTest, SeesTheLayoutAndAFilterSetting) {
  const Config saved = With({"perception.pag_kf=true"});
  EXPECT_EQ(Fields(DiffPolicyInput(saved, With({"perception.pag_kf=true", "perception.filter.window=5"}))),
            (std::vector<std::string>{"perception.filter.window"}));
  EXPECT_EQ(Fields(DiffPolicyInput(saved, With({"perception.pag_kf=true", "env.observation=PAPER"}))),
            (std::vector<std::string>{"env.observation"}));
  EXPECT_EQ(Fields(DiffPolicyInput(saved, With({"perception.pag_kf=true", "perception.fusion.horizon_steps=2"}))),
            (std::vector<std::string>{"perception.fusion.horizon_steps"}));
}

// Settings that do not change what the policy sees are not part of it.
TEST(PolicyInputTest, IgnoresTrainingOnlyAndEnvironmentSettings) {
  const Config a = With({});
  EXPECT_TRUE(DiffPolicyInput(a, With({"perception.online.sample_fraction=0.5", "env.dynamic_obstacles=5",
                                       "agent.gamma=0.9"}))
                  .empty());
}

// Written out with every value, so a later build with other defaults reads
// what this one trained with.
TEST(PolicyInputTest, TheRecordStatesDefaultsAndReadsBackEqual) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("dtd3_policy_input_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const Config saved = With({"perception.pag_kf=true", "perception.filter.gate_eta=7.5"});
  ASSERT_TRUE(WritePolicyInput(dir.string(), saved).ok());
  const util::StatusOr<std::optional<Config>> record = ReadPolicyInput(dir.string());
  ASSERT_TRUE(record.ok()) << record.status();
  ASSERT_TRUE(record->has_value());
  const Config& back = **record;
  EXPECT_TRUE(DiffPolicyInput(saved, back).empty());
  EXPECT_TRUE(back.perception().filter().has_window()) << "a default left implicit";
  EXPECT_EQ(back.perception().filter().window(), saved.perception().filter().window());
  EXPECT_DOUBLE_EQ(back.perception().filter().gate_eta(), 7.5);
  EXPECT_FALSE(back.perception().has_online()) << "training-only settings recorded";
  {
    std::ofstream(dir / kPolicyInputFile, std::ios::trunc) << "perception { pag_kf: maybe }\n";
    const util::StatusOr<std::optional<Config>> bad = ReadPolicyInput(dir.string());
    EXPECT_EQ(bad.status().code(), util::StatusCode::kDataLoss) << "a record that does not parse";
  }
  std::filesystem::remove_all(dir);
  const util::StatusOr<std::optional<Config>> none = ReadPolicyInput(dir.string());
  ASSERT_TRUE(none.ok()) << none.status();
  EXPECT_FALSE(none->has_value()) << "a checkpoint without the record";
}

// A differing setting from the configuration file is taken from the
// checkpoint; one the user set with --set is refused, naming both values.
TEST(PolicyInputTest, TakesTheCheckpointsSettingsAndRefusesAContradictingSet) {
  const Config saved = With({"perception.pag_kf=true", "perception.filter.window=6"});
  Config cfg = With({"env.dynamic_obstacles=5"});
  const std::vector<InputDifference> taken = ResolvePolicyInput(saved, {"env.dynamic_obstacles=5"}, &cfg);
  EXPECT_EQ(Fields(taken), (std::vector<std::string>{"perception.pag_kf", "perception.filter.window"}));
  EXPECT_TRUE(cfg.perception().pag_kf());
  EXPECT_EQ(cfg.perception().filter().window(), 6);
  EXPECT_EQ(cfg.env().dynamic_obstacles(), 5) << "a setting outside the record changed";
  EXPECT_TRUE(DiffPolicyInput(saved, cfg).empty());

  for (const std::string& set : {std::string("perception.pag_kf=false"), std::string("perception.filter=window: 8"),
                                 std::string(" perception.filter.window = 8")}) {
    Config given = With({});
    if (set.find("pag_kf") == std::string::npos) given.mutable_perception()->mutable_filter()->set_window(8);
    given.mutable_perception()->set_pag_kf(set.find("pag_kf") == std::string::npos);
    try {
      ResolvePolicyInput(saved, {set}, &given);
      ADD_FAILURE() << "accepted --set " << set;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      const std::string field = set.find("pag_kf") != std::string::npos ? "perception.pag_kf" : "perception.filter.window";
      EXPECT_NE(what.find(field), std::string::npos) << what;
      EXPECT_NE(what.find(set.find("pag_kf") != std::string::npos ? "trained with perception.pag_kf true"
                                                                  : "trained with perception.filter.window 6"),
                std::string::npos)
          << what;
    }
  }
  // A --set that agrees with the checkpoint is fine.
  Config agree = With({"perception.pag_kf=true", "perception.filter.window=6"});
  EXPECT_TRUE(ResolvePolicyInput(saved, {"perception.pag_kf=true"}, &agree).empty());
}

TEST(PolicyInputTest, AnOverrideSetsItsFieldAndWhatItContains) {
  EXPECT_TRUE(OverrideSets("perception.pag_kf=true", "perception.pag_kf"));
  EXPECT_TRUE(OverrideSets("perception.filter=window: 3", "perception.filter.window"));
  EXPECT_TRUE(OverrideSets(" perception.filter.window = 3", "perception.filter.window"));
  EXPECT_FALSE(OverrideSets("perception.pag_kf_x=1", "perception.pag_kf"));
  EXPECT_FALSE(OverrideSets("perception.filter.window=3", "perception.filter"));
  EXPECT_FALSE(OverrideSets("env.dynamic_obstacles=3", "env.observation"));
}

}  // namespace
}  // namespace dtd3::config
