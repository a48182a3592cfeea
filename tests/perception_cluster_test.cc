// The perception front end through `dtd3 launch`: ATREM trained online by
// the learner from actors' hindsight labels, published with the policy in
// one weights bundle, applied by the actors, saved in the checkpoint and
// run again by `dtd3 eval --checkpoint`.
#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "app/supervisor.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

using namespace std::chrono_literals;

// Parameter: the agent kind, with the extra settings it needs.
class PerceptionClusterTest : public ::testing::TestWithParam<std::vector<std::string>> {
 protected:
  void TearDown() override { sup_.Stop("", 10s); }
  app::Supervisor sup_;
};

TEST_P(PerceptionClusterTest, OnlineAtremTrainsBesideThePolicyAndReachesTheActors) {
  TestRun run("atrem");
  std::vector<std::string> sets = FastClusterSettings();
  sets.insert(sets.end(), GetParam().begin(), GetParam().end());
  sets.insert(sets.end(), {"perception.pag_kf=true", "perception.atrem=true", "perception.online.sample_fraction=0.5",
                           "perception.online.batch_samples=32", "perception.online.min_samples=200",
                           "perception.online.train_every_updates=4", "perception.predictor.batch_size=32",
                           "actor.max_env_steps_per_s=400"});
  const std::string config = run.WriteConfig("s3d2", sets);
  StatusWatcher status(run.config.transport());
  const int launch = sup_.Start("launch", true, {DtdBin(), "launch", "--actors", "1", "--config", config});

  // The learner trains ATREM and the actor runs a bundle that carries it.
  const bool trained = StatusWatcher::WaitFor(
      [&] { return status.Number("learner", 0, "atrem_steps") >= 20 && status.Number("actor", 0, "atrem_step") >= 1; },
      120s);
  ASSERT_TRUE(trained) << "learner: " << status.Latest("learner", 0) << "\nactor: " << status.Latest("actor", 0);
  EXPECT_GT(status.Number("learner", 0, "atrem_samples"), 200) << status.Latest("learner", 0);
  EXPECT_GT(status.Number("learner", 0, "atrem_validated"), 0) << status.Latest("learner", 0);
  EXPECT_GT(status.Number("learner", 0, "atrem_rmse_m"), 0) << status.Latest("learner", 0);
  EXPECT_EQ(status.Number("learner", 0, "rejected_atrem_samples"), 0) << status.Latest("learner", 0);
  EXPECT_EQ(status.Number("actor", 0, "weights_rejected"), 0) << status.Latest("actor", 0);
  EXPECT_GT(status.Number("actor", 0, "atrem_samples_sent"), 0) << status.Latest("actor", 0);
  EXPECT_GT(status.Number("learner", 0, "updates"), 0);

  kill(sup_.children()[launch].pid, SIGINT);
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return !sup_.Poll().empty() || !sup_.children()[launch].running; }, 30s));
  EXPECT_EQ(sup_.children()[launch].exit_code, 0);
  // The checkpoint holds the bundle: the policy and the ATREM it ran with.
  ASSERT_TRUE(std::filesystem::exists(run.dir + "/checkpoint/atrem/atrem_manifest.txt"));
  const Result eval = RunDtd3("eval --config " + config + " --checkpoint " + run.dir + "/checkpoint --episodes 2");
  EXPECT_EQ(eval.status, 0) << eval.output;
}

INSTANTIATE_TEST_SUITE_P(Kinds, PerceptionClusterTest,
                         ::testing::Values(std::vector<std::string>{"agent.kind=TD3"},
                                           std::vector<std::string>{"agent.kind=DYNAMIC_TD3",
                                                                    "replay.sampler=PRIORITIZED"}),
                         [](const ::testing::TestParamInfo<std::vector<std::string>>& info) {
                           return info.param[0].substr(info.param[0].find('=') + 1);
                         });

}  // namespace
}  // namespace dtd3::testing
