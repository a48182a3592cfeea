// Multi-process tests of the distributed service: real dtd3 processes, each
// test on its own DDS domain and namespace, every wait bounded.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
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
TEST_F(ClusterTest, InsertCreditsHoldUnpacedActorsToTheSampleRatio) {
  TestRun run("credits");
  std::vector<std::string> overrides = kFast;
  constexpr double kSpi = 32;  // batch 64: two env steps per update
  overrides.insert(overrides.end(), {"actor.max_env_steps_per_s=0", "replay.samples_per_insert=32",
                                     "replay.samples_per_insert_error_buffer=2000"});
  const std::string config = run.WriteConfig("s1d1", overrides);
  StatusWatcher status(run.config.transport());
  sup_.Start("launch", true, {DtdBin(), "launch", "--actors", "2", "--config", config});
  // Measure after the fill-up phase (min_size_to_sample is free to insert)
  // and after the backlog it leaves: items inserted before the learner's
  // first sample (many, when the learner starts late on a loaded machine)
  // admit kSpi samples each with no new insert, so the window starts only
  // once inserts flow again, i.e. when the limiter binds.
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("learner", 0, "updates") >= 300; }, 90s))
      << status.Latest("learner", 0) << "\nreplay: " << status.Latest("replay", 0);
  const double inserts_at_300 = status.Number("replay", 0, "inserts");
  ASSERT_TRUE(
      StatusWatcher::WaitFor([&] { return status.Number("replay", 0, "inserts") >= inserts_at_300 + 256; }, 90s))
      << status.Latest("replay", 0);
  const double samples0 = status.Number("replay", 0, "samples");
  const double inserts0 = status.Number("replay", 0, "inserts");
  ASSERT_TRUE(
      StatusWatcher::WaitFor([&] { return status.Number("replay", 0, "samples") >= samples0 + 64 * 1500; }, 90s))
      << status.Latest("replay", 0);
  const std::string replay = status.Latest("replay", 0);
  const double ratio = (status.Number("replay", 0, "samples") - samples0) /
                       std::max(1.0, status.Number("replay", 0, "inserts") - inserts0);
  // The error buffer allows +-2000 samples over ~100k; status snapshots add a
  // little. Without credits the ratio here is below 1.
  EXPECT_NEAR(ratio, kSpi, 0.15 * kSpi) << replay;
  EXPECT_GT(status.Number("actor", 0, "credit_wait_s") + status.Number("actor", 1, "credit_wait_s"), 0.0)
      << status.Latest("actor", 0);
  EXPECT_EQ(status.Number("replay", 0, "rejected"), 0) << replay;
}

// The constrained agent through the whole service: prioritized replay, IS
// weights in the loss, the multiplier driven by the actors' episode costs.
TEST_F(ClusterTest, DynamicTd3TrainsThroughLaunchWithPrioritizedReplay) {
  TestRun run("dtd3");
  std::vector<std::string> overrides = kFast;
  // s1d1 episodes cost 1-2 units on average (some none); a limit of 0.1
  // keeps J_c above it most of the time, and fast gains make lambda move
  // within a few dozen episodes.
  overrides.insert(overrides.end(),
                   {"agent.kind=DYNAMIC_TD3", "replay.sampler=PRIORITIZED", "agent.lagrange.cost_limit=0.1",
                    "agent.lagrange.kp=0.05", "agent.lagrange.ki=0.02", "agent.lagrange.window_episodes=5"});
  const std::string config = run.WriteConfig("s1d1", overrides);
  StatusWatcher status(run.config.transport());
  sup_.Start("launch", true, {DtdBin(), "launch", "--actors", "2", "--config", config});
  const bool trained = StatusWatcher::WaitFor(
      [&] { return status.Number("learner", 0, "updates") >= 500 && status.Number("learner", 0, "lambda") > 0.05; },
      90s);
  const std::string learner = status.Latest("learner", 0);
  ASSERT_TRUE(trained) << learner;
  // Why lambda rose: the episodes cost more than the limit. (The agent's
  // own 5-episode window can be at 0 at any one moment; the service's
  // longer window is the steadier witness.)
  EXPECT_GT(status.Number("learner", 0, "episode_cost"), 0.1) << learner;
  EXPECT_GE(status.Number("learner", 0, "lagrange_cost"), 0.0) << learner;
  EXPECT_EQ(status.Number("learner", 0, "cost_limit"), 0.1) << learner;
  EXPECT_GT(status.Number("learner", 0, "critic_loss_cost"), 0.0) << learner;
  // Priorities came back and shaped the sampling: the IS weights that
  // reached the agent are not all 1.
  EXPECT_LT(status.Number("learner", 0, "min_is_weight", 1.0), 0.999) << learner;
  EXPECT_EQ(status.Number("learner", 0, "rejected_batches"), 0) << learner;
  EXPECT_EQ(status.Number("replay", 0, "rejected"), 0) << status.Latest("replay", 0);
}

// Each baseline of the paper's Table I trains through `dtd3 launch` with
// nothing but agent.kind set: actors apply its weights (a SAC run's actors
// build the Gaussian policy head, or its weights would be rejected by
// layout), and the agent's own metric shows its mechanism at work.
struct BaselineCase {
  const char* kind;
  const char* metric;   // reported by the agent, must appear in the status
  double metric_below;  // ... and stay below this (SAC's alpha starts at 0.2, TD3-EE's beta at beta0)
};

void PrintTo(const BaselineCase& c, std::ostream* os) { *os << c.kind; }

class BaselineClusterTest : public ClusterTest, public ::testing::WithParamInterface<BaselineCase> {};

TEST_P(BaselineClusterTest, TrainsThroughLaunchByConfigurationAlone) {
  const BaselineCase& c = GetParam();
  TestRun run(std::string("base_") + c.kind);
  std::vector<std::string> overrides = kFast;
  overrides.push_back(std::string("agent.kind=") + c.kind);
  const std::string config = run.WriteConfig("s1d1", overrides);
  StatusWatcher status(run.config.transport());
  sup_.Start("launch", true, {DtdBin(), "launch", "--actors", "2", "--config", config});
  const bool trained = StatusWatcher::WaitFor(
      [&] {
        return status.Number("learner", 0, "updates") >= 400 && status.Number("actor", 0, "policy_version") >= 5 &&
               status.Number("actor", 1, "policy_version") >= 5;
      },
      90s);
  const std::string learner = status.Latest("learner", 0);
  ASSERT_TRUE(trained) << "learner: " << learner << "\nactor 0: " << status.Latest("actor", 0);
  EXPECT_EQ(status.Number("actor", 0, "weights_rejected"), 0) << status.Latest("actor", 0);
  EXPECT_EQ(status.Number("actor", 1, "weights_rejected"), 0) << status.Latest("actor", 1);
  EXPECT_TRUE(std::isfinite(status.Number("learner", 0, "critic_loss", NAN))) << learner;
  EXPECT_EQ(status.Number("learner", 0, "rejected_batches"), 0) << learner;
  if (c.metric != nullptr) {
    const double value = status.Number("learner", 0, c.metric, NAN);
    EXPECT_TRUE(std::isfinite(value)) << c.metric << " missing: " << learner;
    EXPECT_LT(value, c.metric_below) << learner;
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, BaselineClusterTest,
                         ::testing::Values(BaselineCase{"DDPG", nullptr, 0}, BaselineCase{"SAC", "alpha", 0.2},
                                           BaselineCase{"TD3_EE", "ee_beta", 0.05}),
                         [](const ::testing::TestParamInfo<BaselineCase>& info) {
                           return std::string(info.param.kind);
                         });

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

// A rogue participant on the run's domain sends broken transition batches
// and broken weights: all are rejected and counted, training continues.
TEST_F(ClusterTest, RogueInputIsRejectedAndTrainingGoesOn) {
  TestRun run("rogue");
  const std::string config = run.WriteConfig("s1d1", kFast);
  StatusWatcher status(run.config.transport());
  sup_.Start("launch", true, {DtdBin(), "launch", "--actors", "1", "--config", config});
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("learner", 0, "updates") >= 20; }, 60s));

  dds::DdsContext rogue(run.config.transport(), "rogue");
  dds::TypedWriter<wire::TransitionBatch, wire::TransitionBatchPubSubType> tx(&rogue, dds::topics::kTransitions);
  dds::TypedWriter<wire::Weights, wire::WeightsPubSubType> wx(&rogue, dds::topics::kWeights);
  ASSERT_TRUE(tx.WaitForMatch(1, 10s).ok());
  const dds::TransitionLayout layout = policy::TransitionLayoutFor(run.config);
  auto batch = [&](uint64_t seq) {
    wire::TransitionBatch b;
    b.layout_hash(layout.Hash());
    b.actor_id(99);
    b.incarnation(12345);
    b.seq_no(seq);
    b.obs_dim(static_cast<uint16_t>(layout.obs_dim));
    b.act_dim(static_cast<uint16_t>(layout.act_dim));
    b.count(8);
    b.data(std::vector<float>(8 * layout.floats_per_item(), 0.1f));
    b.flags(std::vector<uint8_t>(8 * 2, 0));
    return b;
  };
  wire::TransitionBatch good = batch(0);
  ASSERT_TRUE(tx.Write(good).ok());
  wire::TransitionBatch nan = batch(1);
  nan.data()[5] = std::numeric_limits<float>::quiet_NaN();
  ASSERT_TRUE(tx.Write(nan).ok());
  wire::TransitionBatch dims = batch(2);
  dims.obs_dim(30);
  ASSERT_TRUE(tx.Write(dims).ok());
  wire::TransitionBatch hash = batch(3);
  hash.layout_hash(layout.Hash() ^ 1);
  ASSERT_TRUE(tx.Write(hash).ok());
  wire::TransitionBatch size = batch(4);
  size.count(9);
  ASSERT_TRUE(tx.Write(size).ok());
  wire::TransitionBatch replayed = batch(0);  // seq_no 0 again: a duplicate, dropped and counted as one
  ASSERT_TRUE(tx.Write(replayed).ok());
  // Well-formed but numbered far ahead: rejected, and it must not move the
  // sender's state, or its next genuine batch would be refused.
  wire::TransitionBatch forged = batch(1 + (uint64_t{1} << 21));
  ASSERT_TRUE(tx.Write(forged).ok());
  // seq_no 1 again: the NaN batch above was rejected, so it left no trace.
  wire::TransitionBatch genuine = batch(1);
  ASSERT_TRUE(tx.Write(genuine).ok());

  dds::TypedWriter<wire::SampleRequest, wire::SampleRequestPubSubType> rx(&rogue, dds::topics::kSampleRequests);
  ASSERT_TRUE(rx.WaitForMatch(1, 10s).ok());
  wire::SampleRequest request;
  request.layout_hash(layout.Hash() ^ 2);
  request.learner_id(0);
  request.request_id(1);
  request.batch_size(64);
  ASSERT_TRUE(rx.Write(request).ok());

  wire::Weights w;
  w.incarnation(uint64_t{1} << 62);  // newer than the learner's: only its content can refuse it
  w.version(1000000);
  w.parts().resize(1);
  w.parts()[0].name("policy");
  w.parts()[0].layout_hash(12345);
  w.parts()[0].params(std::vector<float>(100, 1.0f));
  ASSERT_TRUE(wx.WaitForMatch(1, 10s).ok());
  // The weights topic keeps the last sample only, so the learner's next
  // publish can replace the rogue's before the actor polls: the rogue keeps
  // writing (every 200 ms) until the actor has seen and rejected one.
  auto last_rogue_write = std::chrono::steady_clock::now();
  ASSERT_TRUE(wx.Write(w).ok());
  auto rogue_weights_rejected = [&] {
    if (status.Number("actor", 0, "weights_rejected") >= 1) return true;
    if (std::chrono::steady_clock::now() - last_rogue_write >= 200ms) {
      last_rogue_write = std::chrono::steady_clock::now();
      (void)wx.Write(w);  // a forger does not care whether it was queued
    }
    return false;
  };

  const bool counted = StatusWatcher::WaitFor(
      [&] {
        return rogue_weights_rejected() && status.Number("replay", 0, "invalid_value") >= 1 &&
               status.Number("replay", 0, "dimensions") >= 1 && status.Number("replay", 0, "layout_hash") >= 1 &&
               status.Number("replay", 0, "size") >= 1 && status.Number("replay", 0, "sequence") >= 1 &&
               status.Number("replay", 0, "duplicate_batches") >= 1 &&
               // the rogue's request comes from a second writer while the
               // learner's is live: refused before its layout is looked at
               status.Number("replay", 0, "foreign_requests") >= 1;
      },
      20s);
  EXPECT_TRUE(counted) << "replay: " << status.Latest("replay", 0) << "\nactor: " << status.Latest("actor", 0);
  EXPECT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("replay", 0, "99") >= 16; }, 10s))
      << status.Latest("replay", 0);
  EXPECT_EQ(status.Number("replay", 0, "99"), 16) << "only the two good rogue batches are stored";
  EXPECT_EQ(status.Number("replay", 0, "gap_batches"), 0) << status.Latest("replay", 0);
  EXPECT_LT(status.Number("actor", 0, "policy_version"), 1000000);
  const double updates = status.Number("learner", 0, "updates");
  EXPECT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("learner", 0, "updates") >= updates + 100; }, 60s))
      << status.Latest("learner", 0);
  sup_.Poll();
  EXPECT_TRUE(sup_.children()[0].running) << "launch exited";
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
