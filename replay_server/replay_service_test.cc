// ReplayService in-process: the service on its own participant, the test's
// actors and learner on others, all in this process on a domain and
// namespace of their own, over real DDS (the shm profile). What only
// separate processes show (SIGKILL, restarts, launch) stays in
// tests/cluster_test.cc and tests/replay_restart_test.cc.
#include "replay_server/replay_service.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/config/config.h"
#include "common/dds/dds_context.h"
#include "common/dds/endpoints.h"
#include "common/dds/service_test_util.h"
#include "common/dds/topics.h"
#include "common/dds/wire_checks.h"
#include "replay_server/table.h"

namespace dtd3::replay {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr int kObsDim = 3;
constexpr int kActDim = 2;
constexpr int kBatch = 8;  // transitions per batch

using dds::testing::WaitUntil;

// One replay service running in a thread of this process, and a peer
// participant that plays actors and the learner.
class ReplayServiceTest : public ::testing::Test {
 protected:
  void Start(config::ReplayConfig::Sampler sampler = config::ReplayConfig::UNIFORM) {
    static int runs = 0;
    config_.mutable_transport()->set_domain_id(1 + static_cast<int>((getpid() * 11 + runs * 17) % 230));
    config_.mutable_transport()->set_run_namespace("rs" + std::to_string(getpid()) + "_" + std::to_string(runs++));
    config_.mutable_run()->set_status_period_s(0.1);
    config::ReplayConfig& r = *config_.mutable_replay();
    r.set_sampler(sampler);
    r.set_capacity(1000);
    r.set_min_size_to_sample(kBatch);
    r.set_samples_per_insert(0);  // unlimited: these tests are about the protocol
    r.set_snapshot(false);
    layout_.obs_dim = kObsDim;
    layout_.act_dim = kActDim;
    service_dds_ = std::make_unique<dds::DdsContext>(config_.transport(), "replay", dds::SecurityRole::kReplay);
    service_ = std::make_unique<ReplayService>(config_, layout_, MakeReplayTable(config_, layout_), service_dds_.get(),
                                               stop_.token());
    thread_ = std::thread([this] { exit_status_ = service_->Run(); });
    peer_ = std::make_unique<dds::DdsContext>(config_.transport(), "peer");
    transitions_ = std::make_unique<TransitionWriter>(peer_.get(), dds::topics::kTransitions);
    requests_ = std::make_unique<RequestWriter>(peer_.get(), dds::topics::kSampleRequests);
    priorities_ = std::make_unique<PriorityWriter>(peer_.get(), dds::topics::kPriorities);
    batches_ = std::make_unique<BatchReader>(peer_.get(), dds::topics::kSampleBatches);
    credits_ = std::make_unique<CreditReader>(peer_.get(), dds::topics::kInsertCredits);
    ASSERT_TRUE(transitions_->WaitForMatch(1, 10s).ok());
    ASSERT_TRUE(requests_->WaitForMatch(1, 10s).ok());
    ASSERT_TRUE(priorities_->WaitForMatch(1, 10s).ok());
  }

  // The service stops on its own stop source, within a bound, with status 0.
  void TearDown() override {
    if (!thread_.joinable()) return;
    const auto t0 = Clock::now();
    stop_.RequestStop();
    thread_.join();
    EXPECT_LT(Clock::now() - t0, 5s) << "Run did not return promptly after RequestStop";
    EXPECT_EQ(exit_status_, 0);
  }

  // A well-formed batch of `actor`: transition i has obs[0] = actor * 1e4 +
  // seq * 100 + i (its identity) and reward = -obs[0].
  wire::TransitionBatch Batch(uint32_t actor, uint64_t seq, uint64_t incarnation = 77) const {
    wire::TransitionBatch b;
    b.layout_hash(layout_.Hash());
    b.actor_id(actor);
    b.seq_no(seq);
    b.incarnation(incarnation);
    b.host("test");
    b.pid(1);
    b.obs_dim(kObsDim);
    b.act_dim(kActDim);
    b.count(kBatch);
    b.data(std::vector<float>(kBatch * layout_.floats_per_item(), 0.5f));
    b.flags(std::vector<uint8_t>(kBatch * dds::TransitionLayout::kFlagsPerItem, 0));
    for (int i = 0; i < kBatch; ++i) {
      const float id = static_cast<float>(actor * 10000 + seq * 100 + static_cast<uint64_t>(i));
      b.data()[layout_.obs(kBatch) + static_cast<size_t>(i) * kObsDim] = id;
      b.data()[layout_.reward(kBatch) + static_cast<size_t>(i)] = -id;
    }
    return b;
  }

  wire::SampleRequest Request(uint64_t id, uint32_t size) const {
    wire::SampleRequest r;
    r.layout_hash(layout_.Hash());
    r.learner_id(0);
    r.request_id(id);
    r.batch_size(size);
    return r;
  }

  // The answer to request `id`, within `timeout`; false if none came.
  bool Answer(uint64_t id, wire::SampleBatch* out, std::chrono::milliseconds timeout) {
    bool got = false;
    WaitUntil(
        [&] {
          batches_->Take(
              [&](wire::SampleBatch& b) {
                if (b.request_id() == id) {
                  *out = b;
                  got = true;
                }
              },
              10ms);
          return got;
        },
        timeout);
    return got;
  }

  void Write(wire::TransitionBatch b) { ASSERT_TRUE(transitions_->Write(b).ok()); }

  using TransitionWriter = dds::TypedWriter<wire::TransitionBatch, wire::TransitionBatchPubSubType>;
  using RequestWriter = dds::TypedWriter<wire::SampleRequest, wire::SampleRequestPubSubType>;
  using PriorityWriter = dds::TypedWriter<wire::PriorityUpdate, wire::PriorityUpdatePubSubType>;
  using BatchReader = dds::TypedReader<wire::SampleBatch, wire::SampleBatchPubSubType>;
  using CreditReader = dds::TypedReader<wire::InsertCredit, wire::InsertCreditPubSubType>;

  config::Config config_;
  dds::TransitionLayout layout_;
  util::StopSource stop_;
  std::unique_ptr<dds::DdsContext> service_dds_;
  std::unique_ptr<ReplayService> service_;
  std::thread thread_;
  int exit_status_ = -1;
  std::unique_ptr<dds::DdsContext> peer_;
  std::unique_ptr<TransitionWriter> transitions_;
  std::unique_ptr<RequestWriter> requests_;
  std::unique_ptr<PriorityWriter> priorities_;
  std::unique_ptr<BatchReader> batches_;
  std::unique_ptr<CreditReader> credits_;
};

TEST_F(ReplayServiceTest, StoresBatchesAndAnswersARequestWithTransitionsItStored) {
  Start();
  for (uint64_t seq = 0; seq < 4; ++seq) Write(Batch(3, seq));
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().inserts == 4 * kBatch; }, 10s))
      << "stored " << service_->Counters().inserts;
  wire::SampleRequest r = Request(1, 16);
  ASSERT_TRUE(requests_->Write(r).ok());
  wire::SampleBatch b;
  ASSERT_TRUE(Answer(1, &b, 10s)) << "no answer to sample request 1";
  EXPECT_EQ(b.layout_hash(), layout_.Hash());
  ASSERT_EQ(b.count(), 16u);
  ASSERT_EQ(b.data().size(), 16u * layout_.floats_per_item());
  ASSERT_EQ(b.keys().size(), 16u);
  // Each row is one stored transition, whole: its reward still matches its
  // observation, and its identity is one that was written.
  for (size_t i = 0; i < 16; ++i) {
    const float id = b.data()[layout_.obs(16) + i * kObsDim];
    EXPECT_EQ(b.data()[layout_.reward(16) + i], -id) << "row " << i;
    const int seq = static_cast<int>(id - 30000) / 100, index = static_cast<int>(id - 30000) % 100;
    EXPECT_TRUE(seq >= 0 && seq < 4 && index < kBatch) << "row " << i << " holds " << id;
  }
  const ReplayCounters c = service_->Counters();
  EXPECT_EQ(c.samples, 16);
  EXPECT_EQ(c.senders, 1u);
  EXPECT_EQ(c.gap_batches, 0u);
}

// Every malformed or misnumbered batch is refused and counted by its reason
// (nothing dropped silently), and a good batch after them is stored.
TEST_F(ReplayServiceTest, RefusesEachBadBatchByItsReasonAndStoresTheGoodOnes) {
  Start();
  Write(Batch(5, 0));
  wire::TransitionBatch nan = Batch(5, 1);
  nan.data()[layout_.reward(kBatch)] = std::numeric_limits<float>::quiet_NaN();
  Write(nan);
  wire::TransitionBatch dims = Batch(5, 2);
  dims.obs_dim(kObsDim + 1);
  Write(dims);
  wire::TransitionBatch hash = Batch(5, 3);
  hash.layout_hash(layout_.Hash() ^ 1);
  Write(hash);
  wire::TransitionBatch size = Batch(5, 4);
  size.count(kBatch + 1);
  Write(size);
  Write(Batch(5, 0));                        // the same number again: a duplicate
  Write(Batch(5, 1 + (uint64_t{1} << 21)));  // far ahead: implausible, must not move the state
  Write(Batch(5, 1));                        // the NaN batch left no trace: seq 1 is next
  ASSERT_TRUE(WaitUntil(
      [&] {
        const ReplayCounters c = service_->Counters();
        return c.inserts == 2 * kBatch && c.rejected_invalid_value == 1 && c.rejected_dimensions == 1 &&
               c.rejected_layout_hash == 1 && c.rejected_size == 1 && c.rejected_sequence == 1 &&
               c.duplicate_batches == 1;
      },
      10s));
  const ReplayCounters c = service_->Counters();
  EXPECT_EQ(c.gap_batches, 0u);
  EXPECT_EQ(c.conflicting_batches, 0u);

  // A request of another layout is refused and never answered; the next
  // good one is.
  wire::SampleRequest bad = Request(1, 4);
  bad.layout_hash(layout_.Hash() ^ 2);
  ASSERT_TRUE(requests_->Write(bad).ok());
  wire::SampleRequest good = Request(2, 4);
  ASSERT_TRUE(requests_->Write(good).ok());
  wire::SampleBatch b;
  ASSERT_TRUE(Answer(2, &b, 10s));
  EXPECT_EQ(service_->Counters().bad_requests, 1u);
  EXPECT_FALSE(Answer(1, &b, 200ms)) << "the refused request was answered";
}

// A second DDS writer claiming an actor's id and incarnation gets a sequence
// state of its own (docs/SECURITY.md, "Sender identity"): numbers far ahead
// from it cannot make the genuine writer's next batches duplicates.
TEST_F(ReplayServiceTest, ASecondWriterClaimingAnActorsIdentityCannotMoveItsSequence) {
  Start();
  for (uint64_t seq = 0; seq < 3; ++seq) Write(Batch(0, seq));
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().inserts == 3 * kBatch; }, 10s));
  dds::DdsContext forger_dds(config_.transport(), "forger");
  TransitionWriter forger(&forger_dds, dds::topics::kTransitions);
  ASSERT_TRUE(forger.WaitForMatch(1, 10s).ok());
  for (uint64_t seq : {uint64_t{1000000}, uint64_t{1} << 21}) {
    wire::TransitionBatch b = Batch(0, seq);
    ASSERT_TRUE(forger.Write(b).ok());
  }
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().conflicting_batches >= 2; }, 10s));
  const int64_t before = service_->Counters().inserts;
  for (uint64_t seq = 3; seq < 8; ++seq) Write(Batch(0, seq));
  EXPECT_TRUE(WaitUntil([&] { return service_->Counters().inserts == before + 5 * kBatch; }, 10s))
      << "of the genuine writer's 5 batches after the claim, " << (service_->Counters().inserts - before) / kBatch
      << " were stored";
  const ReplayCounters c = service_->Counters();
  EXPECT_EQ(c.duplicate_batches, 0u);
  EXPECT_EQ(c.gap_batches, 0u) << "the forger's numbers are not the actor's gaps";
}

// Insert credits carry the rate limiter's headroom and the live senders.
TEST_F(ReplayServiceTest, CreditsCountTheLiveSenders) {
  Start();
  Write(Batch(1, 0));
  Write(Batch(2, 0));
  uint32_t senders = 0;
  uint64_t inserts = 0;
  ASSERT_TRUE(WaitUntil(
      [&] {
        credits_->Take(
            [&](wire::InsertCredit& c) {
              if (!dds::InsertCreditOk(c)) return;
              senders = c.senders();
              inserts = c.inserts();
            },
            10ms);
        return senders == 2 && inserts == 2 * kBatch;
      },
      10s))
      << "last credit: senders " << senders << " inserts " << inserts;
}

// Priority updates steer the prioritized sampler: one item with a large
// priority, the rest near zero, is nearly all that is sampled after.
TEST_F(ReplayServiceTest, PriorityUpdatesSteerThePrioritizedSampler) {
  Start(config::ReplayConfig::PRIORITIZED);
  for (uint64_t seq = 0; seq < 4; ++seq) Write(Batch(4, seq));
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().inserts == 4 * kBatch; }, 10s));
  wire::SampleRequest r = Request(1, 4 * kBatch);
  ASSERT_TRUE(requests_->Write(r).ok());
  wire::SampleBatch b;
  ASSERT_TRUE(Answer(1, &b, 10s));
  // The keys of the distinct items sampled, by identity.
  std::map<float, uint64_t> key_of;
  for (size_t i = 0; i < b.count(); ++i) key_of[b.data()[layout_.obs(b.count()) + i * kObsDim]] = b.keys()[i];
  ASSERT_GE(key_of.size(), 2u);
  const uint64_t favourite = key_of.begin()->second;
  wire::PriorityUpdate u;
  u.layout_hash(layout_.Hash());
  u.learner_id(0);
  u.seq_no(1);
  for (const auto& [id, key] : key_of) {
    u.keys().push_back(key);
    u.td_errors().push_back(key == favourite ? 1000.0f : 1e-4f);
  }
  ASSERT_TRUE(priorities_->Write(u).ok());
  ASSERT_TRUE(
      WaitUntil([&] { return service_->Counters().priority_updates >= static_cast<int64_t>(key_of.size()); }, 10s));
  wire::SampleRequest r2 = Request(2, 64);
  ASSERT_TRUE(requests_->Write(r2).ok());
  ASSERT_TRUE(Answer(2, &b, 10s));
  int favourite_rows = 0;
  for (size_t i = 0; i < b.count(); ++i) favourite_rows += b.keys()[i] == favourite;
  // Items never updated keep the initial (max) priority, so not all 64: the
  // favourite holds 1000^0.6 against at most 32 others' shares.
  EXPECT_GT(favourite_rows, 20) << "of 64 rows";
  EXPECT_EQ(service_->Counters().bad_priority_updates, 0u);
}

// One learner asks for samples and sets priorities. A second participant
// writing requests and priority updates (with the learner's id) while the
// learner's writers are live is refused: none of its requests is answered
// and none of its updates reaches the table (dds::SourcePin).
TEST_F(ReplayServiceTest, ASecondWriterCannotRequestOrReprioritiseWhileTheLearnerIsLive) {
  Start(config::ReplayConfig::PRIORITIZED);
  for (uint64_t seq = 0; seq < 4; ++seq) Write(Batch(4, seq));
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().inserts == 4 * kBatch; }, 10s));
  wire::SampleRequest first = Request(1, 4);
  ASSERT_TRUE(requests_->Write(first).ok());
  wire::SampleBatch b;
  ASSERT_TRUE(Answer(1, &b, 10s));
  const uint64_t key = b.keys()[0];
  // Writes a request and a priority update of `writer`'s learner.
  auto send = [&](RequestWriter* requests, PriorityWriter* priorities, uint64_t id, float td) {
    wire::SampleRequest r = Request(id, 4);
    wire::PriorityUpdate u;
    u.layout_hash(layout_.Hash());
    u.learner_id(0);
    u.seq_no(id);
    u.keys().push_back(key);
    u.td_errors().push_back(td);
    return requests->Write(r).ok() && priorities->Write(u).ok();
  };
  bool forged_answered = false;
  auto take_answers = [&] {
    batches_->Take([&](wire::SampleBatch& a) { forged_answered |= a.request_id() >= 100000; }, 10ms);
  };
  uint64_t genuine_id = 2, forged_id = 100000;
  int64_t genuine_updates = 0;
  auto learner_goes_on = [&] {
    EXPECT_TRUE(send(requests_.get(), priorities_.get(), genuine_id++, 1.0f));
    ++genuine_updates;
    take_answers();
  };

  // The forger joins while the learner goes on (so its writers stay live).
  dds::DdsContext forger(config_.transport(), "forger");
  RequestWriter forged_requests(&forger, dds::topics::kSampleRequests);
  PriorityWriter forged_priorities(&forger, dds::topics::kPriorities);
  ASSERT_TRUE(WaitUntil(
      [&] {
        learner_goes_on();
        return forged_requests.matched() >= 1 && forged_priorities.matched() >= 1;
      },
      10s));
  ASSERT_TRUE(WaitUntil(
      [&] {
        learner_goes_on();
        EXPECT_TRUE(send(&forged_requests, &forged_priorities, forged_id++, 1e6f));
        const ReplayCounters c = service_->Counters();
        return c.foreign_requests >= 10 && c.foreign_priority_updates >= 10;
      },
      20s));
  // Whatever was in flight has arrived: the genuine updates all count, the
  // forged ones none, and no forged request was answered.
  ASSERT_TRUE(WaitUntil([&] { return service_->Counters().priority_updates >= genuine_updates; }, 10s));
  for (int i = 0; i < 10; ++i) take_answers();
  EXPECT_EQ(service_->Counters().priority_updates, genuine_updates);
  EXPECT_FALSE(forged_answered);
  EXPECT_EQ(service_->Counters().bad_priority_updates, 0u);
}

}  // namespace
}  // namespace dtd3::replay
