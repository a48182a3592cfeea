// The three services in one process: a replay server, a learner and two
// actors, each a public service class (ReplayService, LearnerService,
// ActorService) built from the configuration by the same builders the
// `dtd3` roles use, each on a participant of its own, on a domain and
// namespace unique to the test, over real DDS. What travels between them
// is exactly what travels between processes; what only processes show
// (launch, SIGKILL, restarts, several hosts) stays in cluster_test.cc and
// its neighbours. Each wait is bounded.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "actor/actor_core.h"
#include "actor/actor_service.h"
#include "common/dds/dds_context.h"
#include "common/dds/endpoints.h"
#include "common/dds/layout.h"
#include "common/dds/topics.h"
#include "common/policy/state_dim.h"
#include "idl/dds/wirePubSubTypes.h"
#include "learner/agent.h"
#include "learner/learner_service.h"
#include "replay_server/replay_service.h"
#include "replay_server/table.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

using namespace std::chrono_literals;

// One service on its own participant and thread, stopped by its own
// StopSource: `main` builds the service on the participant and runs it.
class RunningService {
 public:
  using Main = std::function<int(dds::DdsContext*, util::StopToken)>;
  RunningService(const config::TransportConfig& transport, const std::string& name, dds::SecurityRole role, Main main)
      : dds_(std::make_unique<dds::DdsContext>(transport, name, role)) {
    thread_ = std::thread([this, main = std::move(main)] { exit_status_ = main(dds_.get(), stop_.token()); });
  }
  ~RunningService() { Stop(); }
  RunningService(const RunningService&) = delete;
  RunningService& operator=(const RunningService&) = delete;

  // Stops the service and waits for it; its Run's exit status.
  int Stop() {
    stop_.RequestStop();
    if (thread_.joinable()) thread_.join();
    return exit_status_;
  }

 private:
  std::unique_ptr<dds::DdsContext> dds_;
  util::StopSource stop_;
  std::thread thread_;
  int exit_status_ = -1;
};

// A replay server, a learner (id 0) and actors, all in this process, built
// as RunReplayService, RunLearnerService and RunActorService build them.
class InProcessCluster {
 public:
  explicit InProcessCluster(const config::Config& config)
      : config_(config), layout_(policy::TransitionLayoutFor(config)) {}
  // Actors first, the replay server last, as `dtd3 launch` stops them;
  // each service's Run must have returned 0.
  ~InProcessCluster() {
    for (auto it = actors_.rbegin(); it != actors_.rend(); ++it) {
      EXPECT_EQ((*it)->Stop(), 0) << "an actor";
    }
    if (learner_) {
      EXPECT_EQ(learner_->Stop(), 0) << "the learner";
    }
    if (replay_) {
      EXPECT_EQ(replay_->Stop(), 0) << "the replay server";
    }
  }

  void StartReplay() {
    replay_ = std::make_unique<RunningService>(
        config_.transport(), "replay", dds::SecurityRole::kReplay, [this](dds::DdsContext* dds, util::StopToken stop) {
          replay::ReplayService service(config_, layout_, replay::MakeReplayTable(config_, layout_), dds,
                                        std::move(stop));
          return service.Run();
        });
  }
  void StartLearner() {
    learner_ = std::make_unique<RunningService>(
        config_.transport(), "learner-0", dds::SecurityRole::kLearner,
        [this](dds::DdsContext* dds, util::StopToken stop) {
          learner::LearnerService service(config_, 0, learner::MakeLearnerAgent(config_), dds, std::move(stop));
          return service.Run();
        });
  }
  void StartActor(int id) {
    actors_.push_back(std::make_unique<RunningService>(
        config_.transport(), "actor-" + std::to_string(id), dds::SecurityRole::kActor,
        [this, id](dds::DdsContext* dds, util::StopToken stop) {
          actor::ActorService service(config_, id, std::make_unique<actor::ActorCore>(config_, id), dds,
                                      std::move(stop));
          return service.Run();
        }));
  }
  void StartAll(int actors) {
    StartReplay();
    StartLearner();
    for (int id = 0; id < actors; ++id) StartActor(id);
  }

 private:
  const config::Config config_;
  const dds::TransitionLayout layout_;
  std::unique_ptr<RunningService> replay_;
  std::unique_ptr<RunningService> learner_;
  std::vector<std::unique_ptr<RunningService>> actors_;
};

// Each baseline of the paper's Table I trains through the
// three services with nothing but agent.kind (and its own settings) set:
// actors apply its weights (a SAC run's actors build the Gaussian policy
// head, or its weights would be refused by layout), and the agent's own
// metric shows its mechanism at work.
struct KindCase {
  const char* kind;
  const char* metric;   // reported by the agent, must appear in the status
  double metric_below;  // ... and stay below this (SAC's alpha starts at 0.2, TD3-EE's beta at beta0)
};

void PrintTo(const KindCase& c, std::ostream* os) { *os << c.kind; }

class ServiceClusterTest : public ::testing::TestWithParam<KindCase> {};

TEST_P(ServiceClusterTest, EveryKindTrainsByConfigurationAloneAndItsWeightsReachTheActors) {
  const KindCase& c = GetParam();
  TestRun run(std::string("svc_") + c.kind);
  std::vector<std::string> overrides = FastClusterSettings();
  overrides.push_back(std::string("agent.kind=") + c.kind);
  run.WriteConfig("s1d1", overrides);
  StatusWatcher status(run.config.transport());
  InProcessCluster cluster(run.config);
  cluster.StartAll(2);
  const bool trained = StatusWatcher::WaitFor(
      [&] {
        return status.Number("learner", 0, "updates") >= 400 && status.Number("actor", 0, "policy_version") >= 5 &&
               status.Number("actor", 1, "policy_version") >= 5;
      },
      120s);
  const std::string learner = status.Latest("learner", 0);
  ASSERT_TRUE(trained) << "learner: " << learner << "\nactor 0: " << status.Latest("actor", 0)
                       << "\nreplay: " << status.Latest("replay", 0);
  EXPECT_EQ(status.Number("actor", 0, "weights_rejected"), 0) << status.Latest("actor", 0);
  EXPECT_EQ(status.Number("actor", 1, "weights_rejected"), 0) << status.Latest("actor", 1);
  EXPECT_TRUE(std::isfinite(status.Number("learner", 0, "critic_loss", NAN))) << learner;
  EXPECT_EQ(status.Number("learner", 0, "rejected_batches"), 0) << learner;
  EXPECT_EQ(status.Number("replay", 0, "rejected"), 0) << status.Latest("replay", 0);
  if (c.metric != nullptr) {
    const double value = status.Number("learner", 0, c.metric, NAN);
    EXPECT_TRUE(std::isfinite(value)) << c.metric << " missing: " << learner;
    EXPECT_LT(value, c.metric_below) << learner;
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, ServiceClusterTest,
                         ::testing::Values(KindCase{"DDPG", nullptr, 0}, KindCase{"SAC", "alpha", 0.2},
                                           KindCase{"TD3_EE", "ee_beta", 0.05}),
                         [](const ::testing::TestParamInfo<KindCase>& info) { return std::string(info.param.kind); });

// The constrained agent through the three services: prioritized replay, IS
// weights in the loss, the multiplier driven by the actors' episode costs.
TEST(ServiceClusterDynamicTd3Test, TrainsWithPrioritizedReplayAndEpisodeCostsDriveLambda) {
  TestRun run("svc_dtd3");
  std::vector<std::string> overrides = FastClusterSettings();
  // s1d1 episodes cost 1-2 units on average (some none); a limit of 0.1
  // keeps J_c above it most of the time, and fast gains make lambda move
  // within a few dozen episodes.
  overrides.insert(overrides.end(),
                   {"agent.kind=DYNAMIC_TD3", "replay.sampler=PRIORITIZED", "agent.lagrange.cost_limit=0.1",
                    "agent.lagrange.kp=0.05", "agent.lagrange.ki=0.02", "agent.lagrange.window_episodes=5"});
  run.WriteConfig("s1d1", overrides);
  StatusWatcher status(run.config.transport());
  InProcessCluster cluster(run.config);
  cluster.StartAll(2);
  const bool trained = StatusWatcher::WaitFor(
      [&] { return status.Number("learner", 0, "updates") >= 500 && status.Number("learner", 0, "lambda") > 0.05; },
      120s);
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

TEST(ServiceClusterCreditsTest, InsertCreditsHoldUnpacedActorsToTheSampleRatio) {
  TestRun run("credits");
  std::vector<std::string> overrides = FastClusterSettings();
  constexpr double kSpi = 32;  // batch 64: two env steps per update
  overrides.insert(overrides.end(), {"actor.max_env_steps_per_s=0", "replay.samples_per_insert=32",
                                     "replay.samples_per_insert_error_buffer=2000"});
  run.WriteConfig("s1d1", overrides);
  StatusWatcher status(run.config.transport());
  InProcessCluster cluster(run.config);
  cluster.StartAll(2);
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

// A rogue participant on the run's domain sends broken transition batches
// and broken weights: all are rejected and counted, training continues.
TEST(ServiceClusterRogueTest, RogueInputIsRejectedAndTrainingGoesOn) {
  TestRun run("rogue");
  run.WriteConfig("s1d1", FastClusterSettings());
  StatusWatcher status(run.config.transport());
  InProcessCluster cluster(run.config);
  cluster.StartAll(1);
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
}

}  // namespace
}  // namespace dtd3::testing
