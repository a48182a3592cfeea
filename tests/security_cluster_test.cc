// Secure mode (docs/SECURITY.md) with real processes: a cluster whose every
// participant presents a certificate and permissions from
// deploy/security/make_pki.sh trains; a participant without certificates
// or with a certificate of another CA receives nothing from it and injects
// nothing into it; an actor's certificate cannot create a weights writer.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

#include "app/supervisor.h"
#include "common/dds/endpoints.h"
#include "common/dds/layout.h"
#include "common/env/types.h"
#include "common/policy/state_dim.h"
#include "idl/dds/wirePubSubTypes.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

using namespace std::chrono_literals;

std::string MakePki(const std::string& dir) {
  const std::string cmd = "bash " + SourceDir() + "/deploy/security/make_pki.sh " + dir + " > " + dir + ".log 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return dir;
}

class SecurityClusterTest : public ClusterFixture<> {
 protected:
  // A secure one-actor cluster on its own domain, trained until the actor
  // runs the learner's weights.
  void StartSecureCluster(TestRun* run, StatusWatcher** status) {
    pki_ = MakePki(run->dir + "/pki");
    std::vector<std::string> sets = FastClusterSettings();
    sets.push_back("transport.security_dir=" + pki_);
    config_ = run->WriteConfig("s1d1", sets);
    layout_ = policy::TransitionLayoutFor(run->config);
    watcher_ = std::make_unique<StatusWatcher>(run->config.transport());
    *status = watcher_.get();
    sup_.Start("launch", true, {DtdBin(), "launch", "--actors", "1", "--config", config_});
    ASSERT_TRUE(StatusWatcher::WaitFor(
        [&] {
          return watcher_->Number("learner", 0, "updates") >= 100 && watcher_->Number("actor", 0, "policy_version") >= 2;
        },
        120s))
        << "learner: " << watcher_->Latest("learner", 0) << "\nactor: " << watcher_->Latest("actor", 0)
        << "\nreplay: " << watcher_->Latest("replay", 0);
  }

  // An outsider participant (open, or with other certificates) on the
  // run's domain: what it receives in `listen` and whether its writers
  // ever match a reader of the run.
  struct Outsider {
    int weights_received = 0;
    int status_received = 0;
    size_t transitions_matched = 0;
    size_t weights_matched = 0;
  };
  Outsider Intrude(const config::TransportConfig& transport, std::chrono::seconds listen) {
    // With certificates, each endpoint needs the role that grants it: an
    // actor's identity for weights and transitions, an observer's for status.
    dds::DdsContext ctx(transport, "outsider", dds::SecurityRole::kActor);
    dds::DdsContext observer(transport, "outsider-observer", dds::SecurityRole::kObserver);
    dds::TypedReader<wire::Weights, wire::WeightsPubSubType> weights(&ctx, dds::topics::kWeights);
    dds::TypedReader<wire::Status, wire::StatusPubSubType> status(&observer, dds::topics::kStatus);
    dds::TypedWriter<wire::TransitionBatch, wire::TransitionBatchPubSubType> tx(&ctx, dds::topics::kTransitions);
    Outsider o;
    const auto until = std::chrono::steady_clock::now() + listen;
    wire::TransitionBatch b;  // well-formed: only the security can keep it out
    const dds::TransitionLayout& layout = layout_;
    b.layout_hash(layout.Hash());
    b.actor_id(99);
    b.incarnation(4242);
    b.obs_dim(static_cast<uint16_t>(layout.obs_dim));
    b.act_dim(static_cast<uint16_t>(layout.act_dim));
    b.count(8);
    b.data(std::vector<float>(8 * layout.floats_per_item(), 0.1f));
    b.flags(std::vector<uint8_t>(16, 0));
    uint64_t seq = 0;
    while (std::chrono::steady_clock::now() < until) {
      weights.Take([&](wire::Weights&) { ++o.weights_received; }, 50ms);
      status.Take([&](wire::Status&) { ++o.status_received; }, 0ms);
      b.seq_no(seq++);
      (void)tx.Write(b, 10ms);  // an intruder: it is not matched, so nothing is queued
      o.transitions_matched = std::max(o.transitions_matched, static_cast<size_t>(tx.matched()));
    }
    return o;
  }

  std::unique_ptr<StatusWatcher> watcher_;
  std::string pki_, config_;
  dds::TransitionLayout layout_;
};

TEST_F(SecurityClusterTest, ASecureClusterTrainsAndAnOpenParticipantNeitherReceivesNorInjects) {
  TestRun run("secure_open");
  StatusWatcher* status = nullptr;
  StartSecureCluster(&run, &status);
  if (HasFatalFailure()) return;
  config::TransportConfig open = run.config.transport();
  open.clear_security_dir();
  const Outsider o = Intrude(open, 5s);
  EXPECT_EQ(o.weights_received, 0);
  EXPECT_EQ(o.status_received, 0);
  EXPECT_EQ(o.transitions_matched, 0u);
  const double inserts = status->Number("replay", 0, "inserts");
  EXPECT_TRUE(StatusWatcher::WaitFor([&] { return status->Number("replay", 0, "inserts") > inserts; }, 10s));
  EXPECT_EQ(status->Number("replay", 0, "99"), -1) << "no transition of the outsider stored: "
                                                  << status->Latest("replay", 0);
  EXPECT_EQ(status->Number("replay", 0, "rejected"), 0) << status->Latest("replay", 0);
}

TEST_F(SecurityClusterTest, ACertificateOfAnotherCaIsRejected) {
  TestRun run("secure_ca");
  StatusWatcher* status = nullptr;
  StartSecureCluster(&run, &status);
  if (HasFatalFailure()) return;
  config::TransportConfig other = run.config.transport();
  other.set_security_dir(MakePki(run.dir + "/other_pki"));
  const Outsider o = Intrude(other, 5s);
  EXPECT_EQ(o.weights_received, 0);
  EXPECT_EQ(o.status_received, 0);
  EXPECT_EQ(o.transitions_matched, 0u);
  EXPECT_EQ(status->Number("replay", 0, "99"), -1) << status->Latest("replay", 0);
}

TEST_F(SecurityClusterTest, AnActorCertificateCannotCreateAWeightsWriter) {
  TestRun run("secure_perm");
  const std::string pki = MakePki(run.dir + "/pki");
  run.WriteConfig("s1d1", {"transport.security_dir=" + pki});
  dds::DdsContext actor(run.config.transport(), "forger", dds::SecurityRole::kActor);
  // Its own topics: allowed.
  EXPECT_NO_THROW((dds::TypedWriter<wire::TransitionBatch, wire::TransitionBatchPubSubType>(
      &actor, dds::topics::kTransitions)));
  EXPECT_THROW((dds::TypedWriter<wire::Weights, wire::WeightsPubSubType>(&actor, dds::topics::kWeights)),
               std::runtime_error);
  EXPECT_THROW((dds::TypedWriter<wire::SampleBatch, wire::SampleBatchPubSubType>(&actor, dds::topics::kSampleBatches)),
               std::runtime_error);
  dds::DdsContext observer(run.config.transport(), "watcher", dds::SecurityRole::kObserver);
  EXPECT_THROW((dds::TypedWriter<wire::Status, wire::StatusPubSubType>(&observer, dds::topics::kStatus, 8)),
               std::runtime_error);
}

}  // namespace
}  // namespace dtd3::testing
