// The perception front end through `dtd3 launch`: ATREM trained online by
// the learner from actors' hindsight labels, published with the policy in
// one weights bundle, applied by the actors, saved in the checkpoint and
// run again by `dtd3 eval --checkpoint`; a SIGKILLed learner resumes ATREM
// from its checkpoint.
#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "app/supervisor.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

using namespace std::chrono_literals;

// Parameter: the agent kind, with the extra settings it needs.
class PerceptionClusterTest : public ClusterFixture<::testing::TestWithParam<std::vector<std::string>>> {};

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

// The learner SIGKILLed and restarted from its checkpoint: ATREM resumes
// from the checkpoint's model with its step count, and the running actor
// applies the restarted learner's first bundle (a new incarnation, policy
// and ATREM together) within a second. Over UDP, as restart_test.cc (the
// learner is SIGKILLed under shm in cluster_test.cc).
// Lost: the policy updates and ATREM steps since the last checkpoint (every
// second here) and ATREM's optimiser moments.
class PerceptionRestartTest : public ClusterFixture<> {};

double AtremStepsIn(const std::string& checkpoint) {
  std::ifstream in(checkpoint + "/atrem/online_steps.txt");
  double steps = -1;
  return in >> steps ? steps : -1;
}

TEST_F(PerceptionRestartTest, ARestartedLearnerResumesAtremAndTheActorTakesItsBundleWithinASecond) {
  TestRun run("atrem_restart");
  std::vector<std::string> sets = FastClusterSettings();
  sets.insert(sets.end(), {"perception.pag_kf=true", "perception.atrem=true", "perception.online.sample_fraction=0.5",
                           "perception.online.batch_samples=32", "perception.online.min_samples=200",
                           "perception.online.train_every_updates=4", "perception.predictor.batch_size=32",
                           "actor.max_env_steps_per_s=400", "learner.checkpoint_every_s=1",
                           "transport.participant_profile=udp"});
  const std::string config = run.WriteConfig("s3d2", sets);
  const std::string checkpoint = run.dir + "/checkpoint";
  StatusWatcher status(run.config.transport());
  sup_.Start("replay", true, Role("replay", config));
  sup_.Start("learner", false, Role("learner", config));
  auto actor = Role("actor", config);
  actor.insert(actor.end(), {"--actor-id", "0"});
  sup_.Start("actor-0", false, actor);
  ASSERT_TRUE(StatusWatcher::WaitFor(
      [&] {
        return status.Number("learner", 0, "atrem_steps") >= 20 && status.Number("actor", 0, "atrem_step") >= 1 &&
               AtremStepsIn(checkpoint) >= 1;
      },
      120s))
      << "learner: " << status.Latest("learner", 0) << "\nactor: " << status.Latest("actor", 0);
  const double old_incarnation = status.Number("learner", 0, "weights_incarnation");
  kill(sup_.children()[1].pid, SIGKILL);
  sup_.Poll();
  const double checkpointed_steps = AtremStepsIn(checkpoint);
  ASSERT_GE(checkpointed_steps, 1);

  sup_.Start("learner-restarted", false, Role("learner", config));
  const double new_incarnation = WaitForNewLearnerIncarnation(status, old_incarnation, 60s);
  ASSERT_GT(new_incarnation, old_incarnation) << status.Latest("learner", 0);
  // ATREM resumed from the checkpoint: its step count goes on from there.
  EXPECT_GE(status.Number("learner", 0, "atrem_steps"), checkpointed_steps) << status.Latest("learner", 0);
  // Within 1 s of the first publish the actor runs the new bundle, whose
  // ATREM part is the resumed one (0.2 s status periods on both sides).
  EXPECT_TRUE(StatusWatcher::WaitFor(
      [&] {
        return status.Number("actor", 0, "policy_incarnation") == new_incarnation &&
               status.Number("actor", 0, "atrem_step") >= checkpointed_steps;
      },
      1400ms))
      << "actor: " << status.Latest("actor", 0);
  EXPECT_EQ(status.Number("actor", 0, "weights_rejected"), 0) << status.Latest("actor", 0);
  // And ATREM keeps training.
  const double steps = status.Number("learner", 0, "atrem_steps");
  EXPECT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("learner", 0, "atrem_steps") >= steps + 5; }, 60s))
      << status.Latest("learner", 0);
}

}  // namespace
}  // namespace dtd3::testing
