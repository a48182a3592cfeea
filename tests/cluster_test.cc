// Multi-process tests of the distributed service: real dtd3 processes, each
// test on its own DDS domain and namespace, every wait bounded.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>

#include "app/supervisor.h"
#include "common/dds/endpoints.h"
#include "common/dds/layout.h"
#include "common/dds/weights_signature.h"
#include "common/env/types.h"
#include "common/env/uav_env.h"
#include "common/nn/policy.h"
#include "common/policy/policy_head.h"
#include "common/policy/state_dim.h"
#include "common/util/json_fields.h"
#include "idl/dds/wirePubSubTypes.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

using namespace std::chrono_literals;

const std::vector<std::string>& kFast = FastClusterSettings();

class ClusterTest : public ClusterFixture<> {};

TEST_F(ClusterTest, LaunchTrainsFromTwoActorsWithoutLossAndStopsOnSigint) {
  TestRun run("launch");
  const std::string config = run.WriteConfig("s1d1", kFast);
  StatusWatcher status(run.config.transport());
  const int launch = sup_.Start("launch", true, {DtdBin(), "launch", "--actors", "2", "--config", config});

  const bool trained = StatusWatcher::WaitFor(
      [&] {
        return status.Number("learner", 0, "updates") >= 100 && status.Number("actor", 0, "policy_version") >= 2 &&
               status.Number("actor", 1, "policy_version") >= 2 && status.Number("replay", 0, "senders") == 2;
      },
      90s);
  ASSERT_TRUE(trained) << "learner: " << status.Latest("learner", 0) << "\nactor 0: " << status.Latest("actor", 0)
                       << "\nreplay: " << status.Latest("replay", 0);
  const std::string replay = status.Latest("replay", 0);
  EXPECT_GT(status.Number("replay", 0, "0"), 0) << replay;  // inserts_by_actor
  EXPECT_GT(status.Number("replay", 0, "1"), 0) << replay;
  EXPECT_EQ(status.Number("replay", 0, "gap_batches"), 0) << replay;
  EXPECT_EQ(status.Number("replay", 0, "rejected"), 0) << replay;

  const auto t0 = std::chrono::steady_clock::now();
  kill(sup_.children()[launch].pid, SIGINT);
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return !sup_.Poll().empty() || !sup_.children()[launch].running; }, 15s));
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(sup_.children()[launch].exit_code, 0);
  EXPECT_LT(stop_s, 5.0) << "dtd3 launch took " << stop_s << " s to stop";

  // Nothing lost: everything the actors sent is in the table.
  const std::string logs = run.dir + "/logs/";
  const double sent0 = LastNumberAfter(logs + "actor-0.log", "episodes, ");
  const double sent1 = LastNumberAfter(logs + "actor-1.log", "episodes, ");
  const double stored = LastNumberAfter(logs + "replay-0.log", " inserts ");
  ASSERT_GT(sent0, 0);
  ASSERT_GT(sent1, 0);
  EXPECT_EQ(stored, sent0 + sent1);
  EXPECT_TRUE(std::filesystem::exists(run.dir + "/checkpoint/manifest.txt"));
  // The run's metrics end with the replay server's final status.
  std::ifstream metrics(run.dir + "/metrics.jsonl");
  std::string line, last_replay;
  while (std::getline(metrics, line)) {
    if (line.find("\"role\":\"replay\"") != std::string::npos) last_replay = line;
  }
  EXPECT_EQ(util::JsonNumber(last_replay, "inserts", -1), stored) << last_replay;
  // And every status every process sent, from its first (seq_no 0) on.
  EXPECT_TRUE(EveryStatusRecorded(run.dir + "/metrics.jsonl"));
}

// Unpaced actors would out-run the learner many times over; the replay
// server's insert credits hold them to samples_per_insert.
TEST_F(ClusterTest, LateActorGetsTheCurrentWeightsWithinASecond) {
  TestRun run("late");
  const std::string config = run.WriteConfig("s1d1", kFast);
  StatusWatcher status(run.config.transport());
  sup_.Start("replay", true, Role("replay", config));
  sup_.Start("learner", true, Role("learner", config));
  // The cluster is running: the learner has published and the replay server
  // serves (an actor applies weights and sends once it has found one; the
  // server can take a second or more to start on a loaded machine).
  ASSERT_TRUE(StatusWatcher::WaitFor(
      [&] { return status.Number("learner", 0, "weights_version") >= 1 && status.Number("replay", 0, "size") >= 0; },
      30s))
      << "learner: " << status.Latest("learner", 0) << "\nreplay: " << status.Latest("replay", 0);
  const double version = status.Number("learner", 0, "weights_version");
  auto actor = Role("actor", config);
  actor.insert(actor.end(), {"--actor-id", "7"});
  sup_.Start("actor-7", false, actor);
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("actor", 7, "first_weights_ms") >= 0; }, 30s))
      << status.Latest("actor", 7);
  EXPECT_LT(status.Number("actor", 7, "first_weights_ms"), 1000.0) << status.Latest("actor", 7);
  EXPECT_GE(status.Number("actor", 7, "policy_version"), version);
}

// A learner SIGKILLed and restarted from its checkpoint publishes bundle
// versions of a new incarnation (idl/wire.idl Weights); the running actor
// takes the first one at once although the counter restarted at 1.
TEST_F(ClusterTest, RestartedLearnerResumesAndReachesRunningActorsWithinASecond) {
  TestRun run("relearn");
  std::vector<std::string> overrides = kFast;
  overrides.push_back("learner.checkpoint_every_s=1");
  // The default shared-memory profile: a SIGKILLed learner must not hang
  // the replay server, nor leave its restart deaf (docs/QOS.md
  // "Data-sharing", "Shared-memory ports of a killed process").
  // restart_test.cc kills one over UDP.
  const std::string config = run.WriteConfig("s1d1", overrides);
  StatusWatcher status(run.config.transport());
  sup_.Start("replay", true, Role("replay", config));
  sup_.Start("learner", false, Role("learner", config));
  auto actor = Role("actor", config);
  actor.insert(actor.end(), {"--actor-id", "0"});
  sup_.Start("actor-0", false, actor);
  const std::string manifest = run.dir + "/checkpoint/manifest.txt";
  ASSERT_TRUE(StatusWatcher::WaitFor(
      [&] {
        return status.Number("learner", 0, "updates") >= 300 && status.Number("actor", 0, "policy_version") >= 3 &&
               LastNumberAfter(manifest, "updates ") > 0;  // a checkpoint after some training
      },
      60s))
      << "learner: " << status.Latest("learner", 0) << "\nactor: " << status.Latest("actor", 0);
  const double old_incarnation = status.Number("learner", 0, "weights_incarnation");
  ASSERT_EQ(status.Number("actor", 0, "policy_incarnation"), old_incarnation);
  kill(sup_.children()[1].pid, SIGKILL);
  sup_.Poll();
  const double checkpointed_updates = LastNumberAfter(manifest, "updates ");
  ASSERT_GT(checkpointed_updates, 0);

  sup_.Start("learner-restarted", false, Role("learner", config));
  const double new_incarnation = WaitForNewLearnerIncarnation(status, old_incarnation, 60s);
  ASSERT_GT(new_incarnation, old_incarnation) << status.Latest("learner", 0);
  // It resumed where its checkpoint was, not at update 0.
  EXPECT_GE(status.Number("learner", 0, "updates"), checkpointed_updates) << status.Latest("learner", 0);
  // Within 1 s of the new learner's first publish the actor runs it; the
  // test sees both through 0.2 s status periods, hence the slack.
  const auto seen = std::chrono::steady_clock::now();
  EXPECT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("actor", 0, "policy_incarnation") == new_incarnation; },
                                     1400ms))
      << "actor: " << status.Latest("actor", 0) << "\nlearner: " << status.Latest("learner", 0);
  const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - seen).count();
  RecordProperty("actor_apply_after_restart_s", std::to_string(waited_s));
  EXPECT_EQ(status.Number("actor", 0, "weights_rejected"), 0) << status.Latest("actor", 0);
  // And it trains on: the replay server answers its requests although the
  // killed learner's reader stays matched until its 10 s lease ends
  // (docs/QOS.md, the kReply channel). With the answers on a KEEP_ALL
  // history that dead reader filled it, the new requests went unanswered
  // and training stalled until the learner re-issued them after 30 s.
  const double updates = status.Number("learner", 0, "updates");
  EXPECT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("learner", 0, "updates") >= updates + 100; }, 8s))
      << "learner: " << status.Latest("learner", 0) << "\nreplay: " << status.Latest("replay", 0);
}

TEST_F(ClusterTest, KilledActorDoesNotStopTraining) {
  TestRun run("kill");
  const std::string config = run.WriteConfig("s1d1", kFast);
  StatusWatcher status(run.config.transport());
  sup_.Start("replay", true, Role("replay", config));
  sup_.Start("learner", true, Role("learner", config));
  for (int id : {0, 1}) {
    auto a = Role("actor", config);
    a.insert(a.end(), {"--actor-id", std::to_string(id)});
    sup_.Start("actor-" + std::to_string(id), false, a);
  }
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("learner", 0, "updates") >= 50; }, 60s))
      << status.Latest("learner", 0);
  kill(sup_.children()[2].pid, SIGKILL);  // actor-0, without warning
  const double updates_at_kill = status.Number("learner", 0, "updates");
  const double inserts_at_kill = status.Number("replay", 0, "inserts");
  EXPECT_TRUE(StatusWatcher::WaitFor(
      [&] {
        return status.Number("learner", 0, "updates") >= updates_at_kill + 200 &&
               status.Number("replay", 0, "inserts") >= inserts_at_kill + 500;
      },
      60s))
      << "learner: " << status.Latest("learner", 0) << "\nreplay: " << status.Latest("replay", 0);
  sup_.Poll();
  EXPECT_TRUE(sup_.children()[0].running) << "replay server died";
  EXPECT_TRUE(sup_.children()[1].running) << "learner died";
}

// A run started by dtd3 launch signs its weights (docs/SECURITY.md,
// "Signed weights"): launch writes the run's key, the learner signs every
// bundle, and the actor applies only those. A foreign writer's bundle,
// unsigned or signed with another key, runs ahead of the learner by any
// version: it is never applied (0 s on forged weights), and the learner's
// next bundles are applied as before.
TEST_F(ClusterTest, AForgedBundleIsNeverAppliedInALaunchedRun) {
  TestRun run("forged");
  const std::string config = run.WriteConfig("s1d1", kFast);
  StatusWatcher status(run.config.transport());
  sup_.Start("launch", true, {DtdBin(), "launch", "--actors", "1", "--config", config});
  ASSERT_TRUE(StatusWatcher::WaitFor(
      [&] { return status.Number("learner", 0, "updates") >= 50 && status.Number("actor", 0, "policy_version") >= 2; },
      60s))
      << status.Latest("learner", 0) << "\nactor: " << status.Latest("actor", 0);
  struct stat st {};
  ASSERT_EQ(stat((run.dir + "/weights.key").c_str(), &st), 0) << "launch wrote no key";
  EXPECT_EQ(st.st_mode & 0777, 0600u);

  const nn::PolicyNetwork network(policy::PolicyStateDim(run.config), env::kActDim, run.config.agent().hidden(), 0,
                                  policy::PolicyHeadFor(run.config.agent()),
                                  policy::NetworkKindFor(run.config.agent()));
  dds::DdsContext rogue(run.config.transport(), "rogue");
  dds::TypedWriter<wire::Weights, wire::WeightsPubSubType> wx(&rogue, dds::topics::kWeights);
  ASSERT_TRUE(wx.WaitForMatch(1, 10s).ok());
  wire::Weights forged;
  forged.incarnation(uint64_t{1} << 60);
  forged.version(1000000);
  forged.parts().resize(1);
  forged.parts()[0].name("policy");
  forged.parts()[0].layout_hash(network.LayoutHash());
  forged.parts()[0].params(std::vector<float>(network.num_parameters(), 0.0f));
  wire::Weights other_key = forged;
  other_key.version(1000001);
  dds::WeightsKey(std::vector<uint8_t>(32, 1)).Sign(&other_key);
  // Both, every 100 ms for 3 s (the learner's own publishes can replace a
  // forged sample before the actor polls: keep-last-1). The actor's
  // version is watched all along.
  double worst = 0;
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < until) {
    (void)wx.Write(forged);  // the forger's writes: queued or not, they must not be run
    (void)wx.Write(other_key);
    worst = std::max(worst, status.Number("actor", 0, "policy_version"));
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("actor", 0, "weights_bad_signature") >= 2; }, 10s))
      << status.Latest("actor", 0);
  worst = std::max(worst, status.Number("actor", 0, "policy_version"));
  EXPECT_LT(worst, 1000000) << "a forged bundle was applied";
  EXPECT_EQ(status.Identity("learner", 0).incarnation,
            static_cast<uint64_t>(status.Number("actor", 0, "policy_incarnation")));
  const double version = status.Number("actor", 0, "policy_version");
  EXPECT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("actor", 0, "policy_version") > version + 2; }, 10s))
      << "the actor follows the learner's new versions: " << status.Latest("actor", 0);
}

}  // namespace
}  // namespace dtd3::testing
