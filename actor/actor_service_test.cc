// ActorService in-process: the actor on its own participant; the test plays
// the replay server and the learner on another, all in this process on a
// domain and namespace of their own, over real DDS. What only separate
// processes show (SIGKILL, restarts, launch) stays in tests/.
#include "actor/actor_service.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "actor/actor_core.h"
#include "actor/insert_credit_gate.h"
#include "common/config/config.h"
#include "common/dds/checked_type.h"
#include "common/dds/dds_context.h"
#include "common/dds/endpoints.h"
#include "common/dds/layout.h"
#include "common/dds/qos.h"
#include "common/dds/service_test_util.h"
#include "common/dds/topics.h"
#include "common/dds/weights_signature.h"
#include "common/policy/state_dim.h"

namespace dtd3::actor {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr int kActorId = 3;
constexpr int kBatch = 16;

using dds::testing::WaitUntil;

class ActorServiceTest : public ::testing::Test {
 protected:
  // Extra --set overrides of a fixture.
  virtual std::vector<std::string> Overrides() { return {}; }

  void SetUp() override {
    static int runs = 0;
    std::vector<std::string> overrides = {
        "transport.domain_id=" + std::to_string(1 + (getpid() * 17 + runs * 23) % 230),
        "transport.run_namespace=as" + std::to_string(getpid()) + "_" + std::to_string(runs),
        "run.status_period_s=0.1",
        "agent.kind=TD3",
        "agent.network=MLP",
        "agent.hidden=32",
        "actor.teacher_fraction=0",
        "actor.num_envs=2",
        "actor.batch_transitions=" + std::to_string(kBatch),
        "actor.warmup_policy=UNIFORM",
        "actor.max_env_steps_per_s=0"};
    for (const std::string& o : Overrides()) overrides.push_back(o);
    config_ = config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/easy.textproto", overrides);
    ++runs;
    layout_ = policy::TransitionLayoutFor(config_);
    actor_dds_ = std::make_unique<dds::DdsContext>(config_.transport(), "actor", dds::SecurityRole::kActor);
    service_ = std::make_unique<ActorService>(config_, kActorId, std::make_unique<ActorCore>(config_, kActorId),
                                              actor_dds_.get(), stop_.token());
    thread_ = std::thread([this] { exit_status_ = service_->Run(); });
    peer_ = std::make_unique<dds::DdsContext>(config_.transport(), "peer");
    transitions_ = std::make_unique<TransitionReader>(peer_.get(), dds::topics::kTransitions);
    weights_ = std::make_unique<WeightsWriter>(peer_.get(), dds::topics::kWeights);
    credits_ = std::make_unique<CreditWriter>(peer_.get(), dds::topics::kInsertCredits);
    ASSERT_TRUE(weights_->WaitForMatch(1, 10s).ok());
    ASSERT_TRUE(credits_->WaitForMatch(1, 10s).ok());
    // Unlimited headroom to start with: an actor that finds a replay
    // server waits (up to 2 s) for its first credit.
    Credit(InsertCreditGate::kUnlimitedHeadroom);
  }

  void TearDown() override {
    const auto t0 = Clock::now();
    stop_.RequestStop();
    if (thread_.joinable()) thread_.join();
    // It flushes and waits (bounded) for acknowledgements before returning.
    EXPECT_LT(Clock::now() - t0, 10s) << "Run did not return promptly after RequestStop";
    EXPECT_EQ(exit_status_, 0);
  }

  // Takes the transition batches that arrived, checking each.
  int TakeBatches(std::vector<wire::TransitionBatch>* got) {
    return transitions_->Take([&](wire::TransitionBatch& b) { got->push_back(b); }, 5ms);
  }

  // A bundle whose policy part fits this actor's network (zeros but one).
  wire::Weights GoodBundle(uint64_t incarnation, uint64_t version) {
    ActorCore probe(config_, 0);
    wire::Weights w;
    w.learner_id(0);
    w.incarnation(incarnation);
    w.version(version);
    w.learner_step(version * 10);
    w.parts().resize(1);
    w.parts()[0].name("policy");
    w.parts()[0].layout_hash(probe.network.LayoutHash());
    w.parts()[0].params(std::vector<float>(probe.network.num_parameters(), 0.01f));
    return w;
  }

  void Credit(uint64_t headroom) {
    wire::InsertCredit c;
    c.layout_hash(dds::kInsertCreditVersion);
    c.seq_no(++credit_seq_);
    c.headroom(headroom);
    c.senders(1);
    ASSERT_TRUE(credits_->Write(c, 1s).ok());
  }

  using TransitionReader = dds::TypedReader<wire::TransitionBatch, wire::TransitionBatchPubSubType>;
  using WeightsWriter = dds::TypedWriter<wire::Weights, wire::WeightsPubSubType>;
  using CreditWriter = dds::TypedWriter<wire::InsertCredit, wire::InsertCreditPubSubType>;

  config::Config config_;
  dds::TransitionLayout layout_;
  util::StopSource stop_;
  std::unique_ptr<dds::DdsContext> actor_dds_;
  std::unique_ptr<ActorService> service_;
  std::thread thread_;
  int exit_status_ = -1;
  std::unique_ptr<dds::DdsContext> peer_;
  std::unique_ptr<TransitionReader> transitions_;
  std::unique_ptr<WeightsWriter> weights_;
  std::unique_ptr<CreditWriter> credits_;
  uint64_t credit_seq_ = 0;
};

// Once a replay server reads transitions the actor sends its steps in
// batches numbered 0, 1, 2, ... of its incarnation, every value finite.
TEST_F(ActorServiceTest, SendsNumberedBatchesOfItsSteps) {
  std::vector<wire::TransitionBatch> got;
  ASSERT_TRUE(WaitUntil(
      [&] {
        TakeBatches(&got);
        return got.size() >= 5;
      },
      20s))
      << "batches received: " << got.size();
  const uint64_t incarnation = service_->Counters().incarnation;
  for (size_t i = 0; i < got.size(); ++i) {
    const wire::TransitionBatch& b = got[i];
    EXPECT_EQ(b.seq_no(), i);
    EXPECT_EQ(b.actor_id(), static_cast<uint32_t>(kActorId));
    EXPECT_EQ(b.incarnation(), incarnation);
    EXPECT_EQ(b.layout_hash(), layout_.Hash());
    ASSERT_EQ(b.count(), static_cast<uint32_t>(kBatch));
    ASSERT_EQ(b.data().size(), static_cast<size_t>(kBatch * layout_.floats_per_item()));
    ASSERT_EQ(b.flags().size(), static_cast<size_t>(kBatch * dds::TransitionLayout::kFlagsPerItem));
    for (float v : b.data()) ASSERT_TRUE(std::isfinite(v)) << "batch " << i;
    EXPECT_EQ(b.policy_version(), 0u) << "no bundle applied yet";
  }
}

// A bundle that fits is applied and the transitions after it carry its
// version; one that does not fit, another learner's, and one of an earlier
// learner incarnation are not applied (each counted).
TEST_F(ActorServiceTest, AppliesAFittingBundleAndRefusesTheOthers) {
  wire::Weights misfit = GoodBundle(5, 1);
  misfit.parts()[0].layout_hash(misfit.parts()[0].layout_hash() ^ 1);
  ASSERT_TRUE(weights_->Write(misfit).ok());
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().weights_rejected == 1; }, 10s));
  EXPECT_EQ(service_->Counters().policy_version, 0u);

  wire::Weights good = GoodBundle(5, 2);
  ASSERT_TRUE(weights_->Write(good).ok());
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().policy_version == 2; }, 10s));
  EXPECT_EQ(service_->Counters().policy_incarnation, 5u);

  wire::Weights other = GoodBundle(6, 1);
  other.learner_id(7);
  ASSERT_TRUE(weights_->Write(other).ok());
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().weights_rejected == 2; }, 10s));
  wire::Weights earlier = GoodBundle(4, 9);
  ASSERT_TRUE(weights_->Write(earlier).ok());
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().weights_dropped == 1; }, 10s));
  const ActorCounters c = service_->Counters();
  EXPECT_EQ(c.policy_incarnation, 5u);
  EXPECT_EQ(c.policy_version, 2u);
  EXPECT_EQ(c.weights_applied, 1u);

  // Batches sent from here on were produced by (5, 2).
  std::vector<wire::TransitionBatch> got;
  const uint64_t next = service_->Counters().batches_sent + 1;  // a batch may be half-made
  ASSERT_TRUE(WaitUntil(
      [&] {
        TakeBatches(&got);
        return !got.empty() && got.back().seq_no() >= next;
      },
      20s));
  EXPECT_EQ(got.back().policy_incarnation(), 5u);
  EXPECT_EQ(got.back().policy_version(), 2u);
}

// With no insert headroom the actor holds still (while credits keep
// coming); with unlimited headroom it steps again.
TEST_F(ActorServiceTest, InsertCreditsHoldItBackAndReleaseIt) {
  std::vector<wire::TransitionBatch> got;
  ASSERT_TRUE(WaitUntil(
      [&] {
        TakeBatches(&got);
        return !got.empty();
      },
      20s));
  // Zero headroom, every 20 ms (a credit older than 0.5 s is ignored).
  auto hold_for = [&](std::chrono::milliseconds d, uint64_t headroom) {
    const auto until = Clock::now() + d;
    while (Clock::now() < until) {
      Credit(headroom);
      TakeBatches(&got);
      std::this_thread::sleep_for(20ms);
    }
  };
  hold_for(300ms, 0);
  const int64_t held_at = service_->Counters().env_steps;
  hold_for(700ms, 0);
  EXPECT_EQ(service_->Counters().env_steps, held_at) << "stepped without headroom";
  EXPECT_GT(service_->Counters().credit_wait_s, 0.5);
  hold_for(300ms, InsertCreditGate::kUnlimitedHeadroom);
  EXPECT_GT(service_->Counters().env_steps, held_at) << "did not step again with unlimited headroom";
}

// Only the replay server's writer grants credit while it is live: a second
// writer on the credits topic sending zero headroom four times as often
// does not hold the actor back (before, each of its credits did, so the
// actor waited most of the time). Once the replay server's writer has been
// silent for a second, a new writer (a restarted server) is followed.
TEST_F(ActorServiceTest, ASecondCreditWriterCannotHoldItBackWhileTheReplayServerIsLive) {
  std::vector<wire::TransitionBatch> got;
  ASSERT_TRUE(WaitUntil(
      [&] {
        Credit(InsertCreditGate::kUnlimitedHeadroom);
        TakeBatches(&got);
        return !got.empty();
      },
      20s));
  dds::DdsContext forger(config_.transport(), "forger");
  CreditWriter forged(&forger, dds::topics::kInsertCredits);
  uint64_t forged_seq = 1000000;
  auto forge = [&] {
    wire::InsertCredit c;
    c.layout_hash(dds::kInsertCreditVersion);
    c.seq_no(++forged_seq);
    c.headroom(0);
    c.senders(1);
    EXPECT_TRUE(forged.Write(c, 1s).ok());
  };
  ASSERT_TRUE(WaitUntil(
      [&] {
        Credit(InsertCreditGate::kUnlimitedHeadroom);
        return forged.matched() >= 1;
      },
      10s));
  const double wait_before = service_->Counters().credit_wait_s;
  const int64_t steps_before = service_->Counters().env_steps;
  for (int i = 0; i < 50; ++i) {  // ~1 s: the genuine server every 20 ms, the forger every 5 ms
    Credit(InsertCreditGate::kUnlimitedHeadroom);
    for (int k = 0; k < 4; ++k) {
      forge();
      std::this_thread::sleep_for(5ms);
    }
    TakeBatches(&got);
  }
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().credits_refused >= 100; }, 5s))
      << service_->Counters().credits_refused;
  EXPECT_LT(service_->Counters().credit_wait_s - wait_before, 0.2) << "held back by the forged credits";
  EXPECT_GT(service_->Counters().env_steps, steps_before);

  // The replay server falls silent; the next writer is followed after 1 s.
  const auto silent_from = Clock::now();
  while (Clock::now() - silent_from < 1500ms) {
    forge();
    std::this_thread::sleep_for(10ms);
  }
  const int64_t held_at = service_->Counters().env_steps;
  for (int i = 0; i < 50; ++i) {
    forge();
    TakeBatches(&got);
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(service_->Counters().env_steps, held_at) << "a new writer's credits (zero headroom) were not followed";
}

// A replay server that stops reading fills its queue, and the actor's next
// write blocks (for up to 30 s). Stopping the service ends that write at
// once instead of waiting it out: the writer checks the service's token,
// not only the process-wide flag.
TEST_F(ActorServiceTest, StopEndsAWriteBlockedByAFullReplayQueue) {
  // A reader that has stopped taking, with room for 8 samples: once it is
  // full the actor's unacknowledged batches fill its writer's history.
  namespace fdds = eprosima::fastdds::dds;
  fdds::DataReaderQos qos = dds::ReaderQos(dds::Channel::kStream, 8);
  qos.resource_limits().max_samples = 8;
  qos.resource_limits().max_samples_per_instance = 8;
  qos.resource_limits().allocated_samples = 8;
  fdds::Topic* topic = peer_->GetTopic(
      std::string(dds::topics::kTransitions.info.name),
      fdds::TypeSupport(new dds::CheckedPubSubType<wire::TransitionBatchPubSubType>()));
  fdds::DataReader* stuck = peer_->subscriber()->create_datareader(topic, qos);
  ASSERT_NE(stuck, nullptr);
  uint64_t last = 0;
  int unchanged = 0;
  const auto started = Clock::now();
  const bool blocked = WaitUntil(
      [&] {
        Credit(InsertCreditGate::kUnlimitedHeadroom);
        std::this_thread::sleep_for(100ms);
        const uint64_t sent = service_->Counters().batches_sent;
        // Its counters are copied at status reports: an actor that blocked
        // before its first one still shows 0 batches, so after 3 s a count
        // standing at 0 counts as blocked too.
        const bool running = sent > 0 || Clock::now() - started > 3s;
        unchanged = (sent == last && running) ? unchanged + 1 : 0;
        last = sent;
        return unchanged >= 5;  // no batch went out over five status periods
      },
      30s);
  const auto t0 = Clock::now();
  stop_.RequestStop();
  thread_.join();
  const auto stop_time = Clock::now() - t0;
  peer_->subscriber()->delete_datareader(stuck);
  ASSERT_TRUE(blocked) << "batches sent: " << last;
  // Up to 5 s of it is the bounded wait for acknowledgements at exit.
  EXPECT_LT(stop_time, 8s) << "a blocked write outlived the service's stop";
}

// A run with a key (transport.weights_key_file; dtd3 launch makes one per
// run): bundles that are unsigned or signed with another key are never
// applied, whatever their version; the learner's signed bundle is.
class SignedActorServiceTest : public ActorServiceTest {
 protected:
  std::vector<std::string> Overrides() override { return {"transport.weights_key_file=" + key_file_.path()}; }
  dds::testing::TempWeightsKeyFile key_file_{"dtd3_actor_key"};
};

TEST_F(SignedActorServiceTest, AppliesOnlyBundlesSignedWithTheRunsKey) {
  const dds::WeightsKey key = dds::WeightsKey::FromFile(key_file_.path());
  wire::Weights unsigned_ahead = GoodBundle(uint64_t{1} << 60, 1000000);
  ASSERT_TRUE(weights_->Write(unsigned_ahead).ok());
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().weights_bad_signature == 1; }, 10s));
  wire::Weights other_key = GoodBundle(uint64_t{1} << 60, 1000001);
  dds::WeightsKey(std::vector<uint8_t>(32, 1)).Sign(&other_key);
  ASSERT_TRUE(weights_->Write(other_key).ok());
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().weights_bad_signature == 2; }, 10s));
  // A genuine bundle signed, then changed after signing (its version).
  wire::Weights altered = GoodBundle(5, 1);
  key.Sign(&altered);
  altered.version(999);
  ASSERT_TRUE(weights_->Write(altered).ok());
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().weights_bad_signature == 3; }, 10s));
  EXPECT_EQ(service_->Counters().policy_version, 0u) << "a forged bundle was applied";
  EXPECT_EQ(service_->Counters().weights_applied, 0u);

  wire::Weights genuine = GoodBundle(5, 2);
  key.Sign(&genuine);
  ASSERT_TRUE(weights_->Write(genuine).ok());
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().policy_version == 2; }, 10s));
  const ActorCounters c = service_->Counters();
  EXPECT_EQ(c.policy_incarnation, 5u);
  EXPECT_EQ(c.weights_applied, 1u);
  EXPECT_EQ(c.weights_rejected, 3u);
}

// A key file that is named but missing stops the actor at start, naming it.
TEST(ActorServiceKeyTest, AMissingKeyFileIsAClearErrorAtStart) {
  config::Config config = config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/easy.textproto",
                                             {"transport.weights_key_file=/nonexistent/weights.key",
                                              "actor.teacher_fraction=0", "actor.warmup_policy=UNIFORM"});
  dds::DdsContext dds(config.transport(), "actor");
  try {
    ActorService service(config, 0, std::make_unique<ActorCore>(config, 0), &dds, util::StopToken());
    FAIL() << "an actor started without its key file";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("transport.weights_key_file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dtd3::actor
