// The learner's run checkpoint without DDS: a fresh run resumes nothing,
// a saved one resumes the agent and the online ATREM model with its step
// count, and a checkpoint that cannot be written is a status, not a throw.
#include "learner/learner_checkpoint.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "learner/agent.h"
#include "learner/atrem_online.h"
#include "learner/learner_service.h"
#include "learner/test_util.h"

namespace dtd3::learner {
namespace {

namespace fs = std::filesystem;

config::Config ConfigIn(const std::string& run_dir) {
  return config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/easy.textproto",
                            {"run.run_dir=" + run_dir, "agent.kind=TD3", "agent.network=MLP", "agent.hidden=32",
                             "actor.teacher_fraction=0", "perception.atrem=true", "perception.online.train=true"});
}

TEST(LearnerCheckpointTest, AFreshRunResumesNothingAndStartsAtremFromItsSeed) {
  testing::ScopedTestDir dir{"dtd3_learner_ckpt_"};
  const config::Config c = ConfigIn(dir.path());
  std::unique_ptr<Agent> agent = MakeLearnerAgent(c);
  const util::StatusOr<bool> resumed = ResumeLearner(c, agent.get());
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_FALSE(*resumed);
  util::StatusOr<std::unique_ptr<AtremOnline>> atrem = StartOnlineAtrem(c);
  ASSERT_TRUE(atrem.ok()) << atrem.status();
  EXPECT_EQ((*atrem)->steps(), 0);
}

TEST(LearnerCheckpointTest, ASavedRunResumesTheAgentAndAtremWithItsStepCount) {
  testing::ScopedTestDir dir{"dtd3_learner_ckpt_"};
  const config::Config c = ConfigIn(dir.path());
  std::unique_ptr<Agent> agent = MakeLearnerAgent(c);
  util::StatusOr<std::unique_ptr<AtremOnline>> first = StartOnlineAtrem(c);
  ASSERT_TRUE(first.ok()) << first.status();
  AtremOnline& atrem = **first;
  atrem.ResumeSteps(123);
  std::vector<float> params = atrem.network().FlatParameters();
  for (size_t i = 0; i < params.size(); ++i) params[i] = 0.001f * static_cast<float>(i % 97);
  atrem.network().LoadFlatParameters(params);
  ASSERT_TRUE(SaveLearnerCheckpoint(c, *agent, &atrem).ok());
  EXPECT_TRUE(fs::exists(LearnerCheckpointDir(c) + "-0")) << "the numbered copy";

  std::unique_ptr<Agent> again = MakeLearnerAgent(c);
  const util::StatusOr<bool> resumed = ResumeLearner(c, again.get());
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_TRUE(*resumed);
  util::StatusOr<std::unique_ptr<AtremOnline>> second = StartOnlineAtrem(c);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_EQ((*second)->steps(), 123) << "a resumed learner's bundles go on counting";
  EXPECT_EQ((*second)->network().FlatParameters(), params);
}

TEST(LearnerCheckpointTest, ACheckpointThatCannotBeWrittenIsAStatus) {
  testing::ScopedTestDir dir{"dtd3_learner_ckpt_"};
  const std::string blocked = dir.path() + "/not_a_dir";
  std::ofstream(blocked) << "a file where the run directory should be\n";
  const config::Config c = ConfigIn(blocked);
  std::unique_ptr<Agent> agent = MakeLearnerAgent(c);
  const util::Status st = SaveLearnerCheckpoint(c, *agent, nullptr);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("not_a_dir"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace dtd3::learner
