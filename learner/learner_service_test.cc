// LearnerService in-process: the learner (a small TD3) on its own
// participant; the test plays the replay server and an actor on another,
// all in this process on a domain and namespace of their own, over real DDS.
// What only separate processes show (SIGKILL, restarts, launch) stays in
// tests/cluster_test.cc.
#include "learner/learner_service.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "common/config/config.h"
#include "common/config/policy_input.h"
#include "common/dds/dds_context.h"
#include "common/dds/endpoints.h"
#include "common/dds/layout.h"
#include "common/dds/service_test_util.h"
#include "common/dds/topics.h"
#include "common/dds/weights_signature.h"
#include "common/policy/state_dim.h"
#include "learner/agent.h"
#include "learner/test_util.h"

namespace dtd3::learner {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

using dds::testing::WaitUntil;

class LearnerServiceTest : public ::testing::Test {
 protected:
  // Extra --set overrides of a fixture.
  virtual std::vector<std::string> Overrides() { return {}; }

  void SetUp() override {
    static int runs = 0;
    std::vector<std::string> overrides = {
        "transport.domain_id=" + std::to_string(1 + (getpid() * 13 + runs * 19) % 230),
        "transport.run_namespace=ls" + std::to_string(getpid()) + "_" + std::to_string(runs),
        "run.run_dir=" + dir_.path(),
        "run.status_period_s=0.1",
        "agent.kind=TD3",
        "agent.network=MLP",
        "agent.hidden=32",
        "agent.batch_size=16",
        "actor.teacher_fraction=0",
        "learner.publish_every_updates=5",
        "learner.requests_in_flight=2",
        "learner.checkpoint_every_s=1000"};
    for (const std::string& o : Overrides()) overrides.push_back(o);
    config_ = config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/easy.textproto", overrides);
    ++runs;
    layout_ = policy::TransitionLayoutFor(config_);
    learner_dds_ = std::make_unique<dds::DdsContext>(config_.transport(), "learner", dds::SecurityRole::kLearner);
    service_ =
        std::make_unique<LearnerService>(config_, 0, MakeLearnerAgent(config_), learner_dds_.get(), stop_.token());
    thread_ = std::thread([this] { exit_status_ = service_->Run(); });
    peer_ = std::make_unique<dds::DdsContext>(config_.transport(), "peer");
    requests_ = std::make_unique<RequestReader>(peer_.get(), dds::topics::kSampleRequests);
    priorities_ = std::make_unique<PriorityReader>(peer_.get(), dds::topics::kPriorities);
    batches_ = std::make_unique<BatchWriter>(peer_.get(), dds::topics::kSampleBatches);
    weights_ = std::make_unique<WeightsReader>(peer_.get(), dds::topics::kWeights);
    episodes_ = std::make_unique<EpisodeWriter>(peer_.get(), dds::topics::kEpisodes);
    ASSERT_TRUE(batches_->WaitForMatch(1, 10s).ok());
    ASSERT_TRUE(episodes_->WaitForMatch(1, 10s).ok());
  }

  void TearDown() override {
    const auto t0 = Clock::now();
    stop_.RequestStop();
    if (thread_.joinable()) thread_.join();
    EXPECT_LT(Clock::now() - t0, 10s) << "Run did not return promptly after RequestStop";
    EXPECT_EQ(exit_status_, 0);
    service_.reset();  // before dir_ goes (its checkpoint is written on stop)
  }

  // Answers pending sample requests (at most `max`) with a good batch that
  // `answer` may change; returns how many it answered.
  int Serve(const std::function<void(const wire::SampleRequest&, wire::SampleBatch*)>& answer, int max = 1 << 30) {
    int n = 0;
    requests_->Take(
        [&](wire::SampleRequest& r) {
          wire::SampleBatch b = Batch(r);
          answer(r, &b);
          EXPECT_TRUE(batches_->Write(b).ok());
          ++n;
        },
        5ms, max);
    return n;
  }

  // A well-formed answer to `r`: random transitions of the run's layout.
  wire::SampleBatch Batch(const wire::SampleRequest& r) {
    const size_t n = r.batch_size();
    wire::SampleBatch b;
    b.layout_hash(layout_.Hash());
    b.learner_id(r.learner_id());
    b.request_id(r.request_id());
    b.obs_dim(static_cast<uint16_t>(layout_.obs_dim));
    b.act_dim(static_cast<uint16_t>(layout_.act_dim));
    b.count(static_cast<uint32_t>(n));
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    b.data().resize(n * layout_.floats_per_item());
    for (float& v : b.data()) v = u(rng_);
    b.flags().assign(n * dds::TransitionLayout::kFlagsPerItem, 0);
    b.keys().resize(n);
    for (size_t i = 0; i < n; ++i) b.keys()[i] = next_key_++;
    b.is_weights().assign(n, 1.0f);
    return b;
  }

  // A well-formed report of actor 0's episode `seq` (cost 1, return -5).
  static wire::EpisodeReport EpisodeOf(uint64_t seq) {
    wire::EpisodeReport e;
    e.layout_hash(dds::kEpisodeReportVersion);
    e.actor_id(0);
    e.seq_no(seq);
    e.outcome(0);
    e.steps(10);
    e.episode_cost(1.0);
    e.episode_return(-5.0);
    return e;
  }

  using RequestReader = dds::TypedReader<wire::SampleRequest, wire::SampleRequestPubSubType>;
  using PriorityReader = dds::TypedReader<wire::PriorityUpdate, wire::PriorityUpdatePubSubType>;
  using BatchWriter = dds::TypedWriter<wire::SampleBatch, wire::SampleBatchPubSubType>;
  using WeightsReader = dds::TypedReader<wire::Weights, wire::WeightsPubSubType>;
  using EpisodeWriter = dds::TypedWriter<wire::EpisodeReport, wire::EpisodeReportPubSubType>;

  testing::ScopedTestDir dir_{"dtd3_learner_service_"};
  config::Config config_;
  dds::TransitionLayout layout_;
  util::StopSource stop_;
  std::unique_ptr<dds::DdsContext> learner_dds_;
  std::unique_ptr<LearnerService> service_;
  std::thread thread_;
  int exit_status_ = -1;
  std::unique_ptr<dds::DdsContext> peer_;
  std::unique_ptr<RequestReader> requests_;
  std::unique_ptr<PriorityReader> priorities_;
  std::unique_ptr<BatchWriter> batches_;
  std::unique_ptr<WeightsReader> weights_;
  std::unique_ptr<EpisodeWriter> episodes_;
  std::mt19937 rng_{7};
  uint64_t next_key_ = 1;
};

// The learner keeps its requests in flight, trains on each answer, and
// publishes a bundle every learner.publish_every_updates updates, numbered
// 1, 2, ... within its incarnation.
TEST_F(LearnerServiceTest, TrainsOnEachAnswerAndPublishesNumberedBundles) {
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().replay_present; }, 10s));
  int answered = 0;
  ASSERT_TRUE(WaitUntil(
      [&] {
        answered += Serve([](const wire::SampleRequest& r, wire::SampleBatch*) {
          EXPECT_EQ(r.batch_size(), 16u);
          EXPECT_EQ(r.learner_id(), 0u);
        });
        return service_->Counters().updates >= 20;
      },
      30s))
      << "updates " << service_->Counters().updates << " after " << answered << " answers";
  const LearnerCounters c = service_->Counters();
  EXPECT_EQ(c.rejected_batches, 0u);
  EXPECT_LE(c.updates, answered) << "one update per answer at most";
  EXPECT_GE(c.samples_consumed, 20u * 16u);
  // Bundles: the learner's id and incarnation, versions increasing, each
  // with a policy part.
  uint64_t last_version = 0, bundles = 0;
  ASSERT_TRUE(WaitUntil(
      [&] {
        weights_->Take(
            [&](wire::Weights& w) {
              EXPECT_EQ(w.learner_id(), 0u);
              EXPECT_EQ(w.incarnation(), c.weights_incarnation);
              EXPECT_GT(w.version(), last_version);
              last_version = w.version();
              ++bundles;
              ASSERT_FALSE(w.parts().empty());
              EXPECT_EQ(w.parts()[0].name(), "policy");
              EXPECT_FALSE(w.parts()[0].params().empty());
            },
            5ms);
        Serve([](const wire::SampleRequest&, wire::SampleBatch*) {});
        return last_version >= 3;
      },
      30s))
      << "last bundle version seen " << last_version;
  EXPECT_GE(bundles, 1u);
}

// A batch of another layout, other dimensions, inconsistent sizes or a
// request id never issued is refused and counted; training goes on.
TEST_F(LearnerServiceTest, RefusesMalformedBatchesAndTrainsOnTheNextGoodOne) {
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().replay_present; }, 10s));
  int kind = 0;
  std::vector<std::function<void(wire::SampleBatch*)>> breakers = {
      [&](wire::SampleBatch* b) { b->layout_hash(layout_.Hash() ^ 1); },
      [&](wire::SampleBatch* b) { b->obs_dim(static_cast<uint16_t>(layout_.obs_dim + 1)); },
      [&](wire::SampleBatch* b) { b->data().pop_back(); },
      [&](wire::SampleBatch* b) { b->request_id(1u << 30); },
  };
  // One broken answer of each kind, to the first four requests.
  ASSERT_TRUE(WaitUntil(
      [&] {
        if (kind < static_cast<int>(breakers.size())) {
          Serve([&](const wire::SampleRequest&, wire::SampleBatch* b) { breakers[static_cast<size_t>(kind++)](b); },
                static_cast<int>(breakers.size()) - kind);
        }
        return service_->Counters().rejected_batches >= breakers.size();
      },
      30s))
      << "rejected " << service_->Counters().rejected_batches;
  EXPECT_EQ(service_->Counters().updates, 0);
  // A refused answer closes its request (a new one follows at once), except
  // the one with an unknown id, which leaves its request open: training
  // goes on in the other slot.
  ASSERT_TRUE(WaitUntil(
      [&] {
        Serve([](const wire::SampleRequest&, wire::SampleBatch*) {});
        return service_->Counters().updates >= 5;
      },
      20s))
      << "updates after the refused batches: " << service_->Counters().updates;
  EXPECT_EQ(service_->Counters().rejected_batches, breakers.size());
}

// An episode report with a negative cost, a non-finite return or another
// format is refused and counted; good ones are taken.
TEST_F(LearnerServiceTest, RefusesBadEpisodeReports) {
  wire::EpisodeReport good = EpisodeOf(1);
  ASSERT_TRUE(episodes_->Write(good).ok());
  wire::EpisodeReport negative = EpisodeOf(2);
  negative.episode_cost(-1.0);
  ASSERT_TRUE(episodes_->Write(negative).ok());
  wire::EpisodeReport nan = EpisodeOf(3);
  nan.episode_return(std::numeric_limits<double>::quiet_NaN());
  ASSERT_TRUE(episodes_->Write(nan).ok());
  wire::EpisodeReport foreign = EpisodeOf(4);
  foreign.layout_hash(12345);
  ASSERT_TRUE(episodes_->Write(foreign).ok());
  wire::EpisodeReport good2 = EpisodeOf(5);
  ASSERT_TRUE(episodes_->Write(good2).ok());
  ASSERT_TRUE(WaitUntil(
      [&] {
        const LearnerCounters c = service_->Counters();
        return c.episodes == 2 && c.rejected_episodes == 3;
      },
      10s))
      << "episodes " << service_->Counters().episodes << " rejected " << service_->Counters().rejected_episodes;
}

// An episode report counts once per writer and number: one its writer
// re-sends (after a rematch) is a duplicate; another writer's numbers, even
// claiming the same actor far ahead, are its own and do not make the first
// writer's next report look old.
TEST_F(LearnerServiceTest, AResentEpisodeReportCountsOnceAndAnotherWritersNumbersAreItsOwn) {
  for (uint64_t seq : {1, 2, 3, 2}) {
    wire::EpisodeReport e = EpisodeOf(seq);
    ASSERT_TRUE(episodes_->Write(e).ok());
  }
  dds::DdsContext forger(config_.transport(), "forger");
  EpisodeWriter forged(&forger, dds::topics::kEpisodes);
  ASSERT_TRUE(forged.WaitForMatch(1, 10s).ok());
  wire::EpisodeReport ahead = EpisodeOf(1000000);
  ASSERT_TRUE(forged.Write(ahead).ok());
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().episodes == 4; }, 10s));
  wire::EpisodeReport next = EpisodeOf(4);
  ASSERT_TRUE(episodes_->Write(next).ok());
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().episodes == 5; }, 10s))
      << "episodes " << service_->Counters().episodes;
  EXPECT_EQ(service_->Counters().duplicate_episodes, 1u);
}

// One replay server answers the learner. A second writer answering the same
// requests while the replay server's writer is live is refused: the learner
// trains only on the genuine answers (before, on both: a late answer to a
// known request is used).
TEST_F(LearnerServiceTest, ASecondBatchWriterCannotFeedItWhileTheReplayServerIsLive) {
  int genuine = 0;
  ASSERT_TRUE(WaitUntil(
      [&] {
        genuine += Serve([](const wire::SampleRequest&, wire::SampleBatch*) {});
        return genuine >= 2;
      },
      20s));
  dds::DdsContext forger(config_.transport(), "forger");
  BatchWriter forged(&forger, dds::topics::kSampleBatches);
  ASSERT_TRUE(WaitUntil(
      [&] {
        genuine += Serve([](const wire::SampleRequest&, wire::SampleBatch*) {});
        return forged.matched() >= 1;
      },
      10s));
  ASSERT_TRUE(WaitUntil(
      [&] {
        genuine += Serve([&](const wire::SampleRequest&, wire::SampleBatch* b) {
          wire::SampleBatch copy = *b;  // the same request answered again, by the forger
          EXPECT_TRUE(forged.Write(copy).ok());
        });
        return service_->Counters().foreign_batches >= 10;
      },
      20s))
      << "foreign batches " << service_->Counters().foreign_batches;
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().updates >= genuine - 2; }, 10s));
  EXPECT_LE(service_->Counters().updates, genuine) << "trained on forged answers";
}

// With transport.weights_key_file every bundle carries the HMAC of the
// run's key over all of it.
class SignedLearnerServiceTest : public LearnerServiceTest {
 protected:
  std::vector<std::string> Overrides() override { return {"transport.weights_key_file=" + key_file_.path()}; }
  dds::testing::TempWeightsKeyFile key_file_{"dtd3_learner_key"};
};

TEST_F(SignedLearnerServiceTest, SignsEveryBundleWithTheRunsKey) {
  const dds::WeightsKey key = dds::WeightsKey::FromFile(key_file_.path());
  const dds::WeightsKey other(std::vector<uint8_t>(32, 1));
  int bundles = 0;
  ASSERT_TRUE(WaitUntil(
      [&] {
        weights_->Take(
            [&](wire::Weights& w) {
              ++bundles;
              EXPECT_TRUE(key.Verifies(w)) << "bundle " << w.version();
              EXPECT_FALSE(other.Verifies(w));
            },
            5ms);
        Serve([](const wire::SampleRequest&, wire::SampleBatch*) {});
        return bundles >= 3;
      },
      30s))
      << "bundles seen " << bundles;
}

// Every checkpoint says what its policy's input is (policy_input.textproto):
// a learner of the same run resumes from it, and one whose front end differs
// with the same state size (PAG-KF against ATREM) refuses it at start,
// naming the setting and both values.
TEST(LearnerServiceResumeTest, RefusesACheckpointOfAnotherPolicyInput) {
  testing::ScopedTestDir dir{"dtd3_learner_resume_"};
  auto config_with = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> o = {"transport.domain_id=" + std::to_string(1 + (getpid() * 7) % 230),
                                  "transport.run_namespace=lr" + std::to_string(getpid()),
                                  "run.run_dir=" + dir.path(),
                                  "agent.kind=TD3",
                                  "agent.network=MLP",
                                  "agent.hidden=32",
                                  "actor.teacher_fraction=0"};
    o.insert(o.end(), extra.begin(), extra.end());
    return config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/easy.textproto", o);
  };
  const config::Config kf = config_with({"perception.pag_kf=true"});
  const config::Config atrem = config_with({"perception.atrem=true"});
  ASSERT_EQ(policy::PolicyStateLayoutFor(kf).size(), policy::PolicyStateLayoutFor(atrem).size())
      << "the case a size check cannot see";
  dds::DdsContext dds(kf.transport(), "learner");
  util::StopSource stopped;
  stopped.RequestStop();  // Run loads (or not), saves its checkpoint and returns
  {
    LearnerService first(kf, 0, MakeLearnerAgent(kf), &dds, stopped.token());
    ASSERT_EQ(first.Run(), 0);
  }
  const util::StatusOr<std::optional<config::Config>> saved = config::ReadPolicyInput(dir.path() + "/checkpoint");
  ASSERT_TRUE(saved.ok() && saved->has_value()) << saved.status();
  EXPECT_TRUE((*saved)->perception().pag_kf());
  {
    LearnerService again(kf, 0, MakeLearnerAgent(kf), &dds, stopped.token());
    EXPECT_EQ(again.Run(), 0) << "the same run did not resume";
  }
  LearnerService other(atrem, 0, MakeLearnerAgent(atrem), &dds, stopped.token());
  try {
    other.Run();
    FAIL() << "resumed a checkpoint of another front end";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("perception.pag_kf (false)"), std::string::npos) << what;
    EXPECT_NE(what.find("trained with perception.pag_kf true"), std::string::npos) << what;
  }
}

// The run's own checkpoint that does not load (here a truncated state.pt)
// stops the learner with an error: training from scratch would overwrite
// it at the first checkpoint.
TEST(LearnerServiceResumeTest, ACheckpointThatDoesNotLoadStopsTheLearnerAndIsKept) {
  testing::ScopedTestDir dir{"dtd3_learner_corrupt_"};
  const config::Config c = config::LoadConfig(
      std::string(DTD3_SOURCE_DIR) + "/deploy/configs/easy.textproto",
      {"transport.domain_id=" + std::to_string(1 + (getpid() * 11) % 230),
       "transport.run_namespace=lc" + std::to_string(getpid()), "run.run_dir=" + dir.path(), "agent.kind=TD3",
       "agent.network=MLP", "agent.hidden=32", "actor.teacher_fraction=0"});
  dds::DdsContext dds(c.transport(), "learner");
  util::StopSource stopped;
  stopped.RequestStop();
  {
    LearnerService first(c, 0, MakeLearnerAgent(c), &dds, stopped.token());
    ASSERT_EQ(first.Run(), 0);
  }
  const std::string state = dir.path() + "/checkpoint/state.pt";
  ASSERT_TRUE(std::filesystem::exists(state));
  std::filesystem::resize_file(state, std::filesystem::file_size(state) / 2);
  const auto truncated = std::filesystem::file_size(state);
  LearnerService again(c, 0, MakeLearnerAgent(c), &dds, stopped.token());
  EXPECT_NE(again.Run(), 0) << "trained over a checkpoint it could not load";
  EXPECT_EQ(std::filesystem::file_size(state), truncated) << "the checkpoint was replaced";
}

TEST(LearnerServiceKeyTest, AMissingKeyFileIsAClearErrorAtStart) {
  const config::Config config =
      config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/easy.textproto",
                         {"transport.weights_key_file=/nonexistent/weights.key", "agent.kind=TD3", "agent.network=MLP",
                          "agent.hidden=32", "actor.teacher_fraction=0"});
  dds::DdsContext dds(config.transport(), "learner");
  try {
    LearnerService service(config, 0, MakeLearnerAgent(config), &dds, util::StopToken());
    FAIL() << "a learner started without its key file";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("transport.weights_key_file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dtd3::learner
