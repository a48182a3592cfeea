// fuzz_make_seeds OUT_DIR: writes the generated seed corpus of every wire,
// snapshot and checkpoint fuzz target into OUT_DIR/<target>/ (the files
// checked in under tests/fuzz/corpus/). The config seeds are copies of
// deploy/configs/ plus hand-written files, not generated here.
// Valid messages for the fixed receivers of fuzz_common.h, and a few that
// each check must refuse, so every branch starts covered.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/dds/layout.h"
#include "common/nn/policy.h"
#include "idl/dds/wirePubSubTypes.h"
#include "learner/checkpoint.h"
#include "replay_server/sequence_tracker.h"
#include "replay_server/snapshot.h"
#include "replay_server/table.h"
#include "tests/fuzz/fuzz_common.h"

using namespace dtd3;
namespace fs = std::filesystem;

namespace {

std::string g_out;

void Write(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path dir = fs::path(g_out) / target;
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

wire::TransitionBatch Batch(uint32_t actor, uint64_t incarnation, uint64_t seq, uint32_t count) {
  const dds::TransitionLayout layout = fuzz::FuzzLayout();
  wire::TransitionBatch m;
  m.layout_hash(layout.Hash());
  m.actor_id(actor);
  m.seq_no(seq);
  m.incarnation(incarnation);
  m.host("host-1");
  m.pid(4242);
  m.policy_version(3);
  m.obs_dim(4);
  m.act_dim(2);
  m.count(count);
  m.data().resize(static_cast<size_t>(count) * layout.floats_per_item());
  for (size_t i = 0; i < m.data().size(); ++i) m.data()[i] = 0.25f * static_cast<float>(i % 9) - 1.0f;
  m.flags().assign(static_cast<size_t>(count) * dds::TransitionLayout::kFlagsPerItem, 0);
  m.flags()[static_cast<size_t>(count) - 1] = 1;  // the last one terminated
  return m;
}

void TransitionBatches() {
  const char* t = "fuzz_transition_batch";
  auto enc = [](wire::TransitionBatch m) { return fuzz::EncodeCdr<wire::TransitionBatchPubSubType>(m); };
  Write(t, "next_of_known_sender", enc(Batch(1, 7, 6, 3)));
  Write(t, "gap_of_known_sender", enc(Batch(1, 7, 9, 2)));
  Write(t, "new_sender", enc(Batch(2, 99, 0, 1)));
  Write(t, "full_table", enc(Batch(3, 1, 0, static_cast<uint32_t>(fuzz::kFuzzCapacity))));
  wire::TransitionBatch nan = Batch(2, 99, 0, 2);
  nan.data()[nan.data().size() - 1] = std::numeric_limits<float>::quiet_NaN();
  Write(t, "nan_value", enc(nan));
  wire::TransitionBatch flag = Batch(2, 99, 0, 2);
  flag.flags()[0] = 2;
  Write(t, "bad_flag", enc(flag));
  wire::TransitionBatch hash = Batch(2, 99, 0, 2);
  hash.layout_hash(1);
  Write(t, "bad_layout_hash", enc(hash));
  Write(t, "replayed_seq_no", enc(Batch(1, 7, 5, 1)));
  // Regression (docs/FUZZING.md, "Found and fixed"): a non-zero first octet
  // of the encapsulation made the generated deserialize throw.
  Write(t, "bad_encapsulation", std::string("\x01\x00\x00\x00\x00\x00\x00\x00", 8));
}

void SampleRequests() {
  const char* t = "fuzz_sample_request";
  for (uint32_t b : {1u, 8u, 65536u, 65537u}) {
    wire::SampleRequest r;
    r.layout_hash(fuzz::FuzzLayout().Hash());
    r.learner_id(0);
    r.request_id(b);
    r.batch_size(b);
    Write(t, "batch_" + std::to_string(b), fuzz::EncodeCdr<wire::SampleRequestPubSubType>(r));
  }
}

void PriorityUpdates() {
  const char* t = "fuzz_priority_update";
  auto make = [](std::vector<uint64_t> keys, std::vector<float> td) {
    wire::PriorityUpdate u;
    u.layout_hash(fuzz::FuzzLayout().Hash());
    u.learner_id(0);
    u.seq_no(1);
    u.keys(keys);
    u.td_errors(td);
    return fuzz::EncodeCdr<wire::PriorityUpdatePubSubType>(u);
  };
  Write(t, "live_keys", make({1000, 1001, 1015}, {0.5f, 2.0f, 0.0f}));
  Write(t, "stale_keys", make({1, 999, 1016, 5000}, {1.0f, 1.0f, 1.0f, 1.0f}));
  Write(t, "duplicate_keys", make({1003, 1003}, {1.0f, 3.0f}));
  Write(t, "non_finite", make({1002}, {std::numeric_limits<float>::infinity()}));
  Write(t, "size_mismatch", make({1002, 1003}, {1.0f}));
}

void Weights() {
  const char* t = "fuzz_weights";
  auto make = [](uint64_t incarnation, uint64_t version, size_t n, bool atrem) {
    wire::Weights w;
    w.learner_id(0);
    w.incarnation(incarnation);
    w.version(version);
    w.learner_step(100);
    w.publish_time_ns(1);
    w.parts().resize(atrem ? 2 : 1);
    w.parts()[0].name("policy");
    w.parts()[0].layout_hash(fuzz::kFuzzPolicyHash);
    w.parts()[0].params().resize(n);
    for (size_t i = 0; i < n; ++i) w.parts()[0].params()[i] = 0.1f * static_cast<float>(i);
    if (atrem) {
      w.parts()[1].name("atrem");
      w.parts()[1].layout_hash(fuzz::kFuzzAtremHash);
      w.parts()[1].params().assign(fuzz::kFuzzAtremFloats, 0.5f);
    }
    return w;
  };
  auto enc = [](wire::Weights w) { return fuzz::EncodeCdr<wire::WeightsPubSubType>(w); };
  Write(t, "newer_version", enc(make(10, 6, fuzz::kFuzzPolicyFloats, false)));
  Write(t, "with_atrem", enc(make(10, 7, fuzz::kFuzzPolicyFloats, true)));
  Write(t, "newer_incarnation", enc(make(11, 1, fuzz::kFuzzPolicyFloats, true)));
  Write(t, "same_version", enc(make(10, 5, fuzz::kFuzzPolicyFloats, false)));
  Write(t, "older_incarnation", enc(make(9, 50, fuzz::kFuzzPolicyFloats, false)));
  Write(t, "wrong_size", enc(make(10, 6, 3, false)));
  wire::Weights nan = make(10, 6, fuzz::kFuzzPolicyFloats, true);
  nan.parts()[1].params()[7] = std::numeric_limits<float>::quiet_NaN();
  Write(t, "non_finite", enc(nan));
}

void EpisodeReports() {
  const char* t = "fuzz_episode_report";
  auto make = [](double cost, double ret) {
    wire::EpisodeReport e;
    e.layout_hash(dds::kEpisodeReportVersion);
    e.actor_id(1);
    e.seq_no(4);
    e.policy_version(3);
    e.outcome(1);
    e.steps(120);
    e.flight_time_s(12.0);
    e.trajectory_m(80.0);
    e.energy(3.5);
    e.episode_cost(cost);
    e.episode_return(ret);
    e.min_gap_m(1.5);
    return fuzz::EncodeCdr<wire::EpisodeReportPubSubType>(e);
  };
  Write(t, "costly", make(25.0, -12.5));
  Write(t, "safe", make(0.0, 70.0));
  Write(t, "huge_cost", make(1e300, 0.0));
  Write(t, "negative_cost", make(-1.0, 0.0));
}

void InsertCredits() {
  const char* t = "fuzz_insert_credit";
  auto make = [](uint64_t headroom, uint32_t senders) {
    wire::InsertCredit c;
    c.layout_hash(dds::kInsertCreditVersion);
    c.seq_no(12);
    c.inserts(5000);
    c.headroom(headroom);
    c.senders(senders);
    return fuzz::EncodeCdr<wire::InsertCreditPubSubType>(c);
  };
  Write(t, "limited", make(640, 2));
  Write(t, "exhausted", make(0, 3));
  Write(t, "unlimited", make(uint64_t{1} << 62, 1));
  Write(t, "no_senders", make(100, 0));
}

void Statuses() {
  const char* t = "fuzz_status";
  auto make = [](const std::string& role, uint32_t id, const std::string& json) {
    wire::Status s;
    s.role(role);
    s.id(id);
    s.host("h1");
    s.pid(4702);
    s.incarnation(1751000000000000ull);
    s.seq_no(23);
    s.time_ns(1751000000000000000ull);
    s.json(json);
    return fuzz::EncodeCdr<wire::StatusPubSubType>(s);
  };
  Write(t, "actor",
        make("actor", 1,
             "{\"env_steps\":300,\"env_steps_per_s\":1498.2,\"episodes\":2,\"policy_version\":3,"
             "\"policy_incarnation\":1,\"weights_rejected\":0}"));
  Write(t, "learner",
        make("learner", 0,
             "{\"updates\":18044,\"updates_per_s\":240.3,\"weights_version\":361,"
             "\"weights_incarnation\":1,\"critic_loss\":247.8}"));
  Write(t, "replay",
        make("replay", 0,
             "{\"size\":1120,\"inserts\":1120,\"rejected\":0,\"rejected_by_reason\":"
             "{\"layout_hash\":0,\"sequence\":0}}"));
  Write(t, "foreign_role", make("rogue", 0, "{}"));
}

void Snapshots() {
  const char* t = "fuzz_snapshot";
  const fs::path tmp = fs::temp_directory_path() / "dtd3_make_seeds_snapshot";
  for (int items : {0, 10}) {
    replay::Table table(replay::TablePartsFrom(fuzz::FuzzReplayConfig(config::ReplayConfig::PRIORITIZED)),
                        replay::TransitionShape{4, 2});
    if (items > 0) {
      replay::TransitionBatch b(items, table.shape());
      for (size_t i = 0; i < b.obs.size(); ++i) b.obs[i] = static_cast<float>(i) * 0.5f;
      for (int i = 0; i < items; ++i) b.actor_id[i] = i % 2;
      if (!table.InsertBatch(b.Span(), nullptr, std::chrono::nanoseconds(0), nullptr).ok()) std::abort();
    }
    replay::SequenceTracker sequences;
    if (items > 0) {
      sequences.Commit(0, 11, 4);
      sequences.Commit(1, 12, 2);
    }
    replay::SnapshotContents c;
    c.layout_hash = fuzz::FuzzLayout().Hash();
    c.created_unix_ns = 1751000000000000000ull;
    table.Export(&c.table);
    c.senders = sequences.Export();
    c.sequence_gaps = sequences.gaps();
    fs::remove_all(tmp);
    if (!replay::WriteSnapshot(tmp.string(), c).ok()) std::abort();
    Write(t, "table_" + std::to_string(items), ReadAll(tmp / replay::kSnapshotFileName));
  }
  fs::remove_all(tmp);
}

void Checkpoints() {
  const char* t = "fuzz_checkpoint";
  const fs::path tmp = fs::temp_directory_path() / "dtd3_make_seeds_checkpoint";
  for (nn::PolicyHead head : {nn::PolicyHead::kDeterministic, nn::PolicyHead::kGaussian}) {
    nn::PolicyNetwork net(4, 2, 4, /*seed=*/1, head);
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    learner::CheckpointManifest m;
    m.kind = head == nn::PolicyHead::kGaussian ? "SAC" : "TD3";
    m.obs_dim = 4;
    m.act_dim = 2;
    m.hidden = 4;
    m.policy_head = head;
    m.policy_layout_hash = net.LayoutHash();
    m.policy_floats = net.num_parameters();
    m.updates = 1000;
    if (!learner::WriteManifest(tmp.string(), m).ok() ||
        !learner::WritePolicyFile(tmp.string(), net.FlatParameters()).ok()) {
      throw std::runtime_error("cannot write the checkpoint seed in " + tmp.string());
    }
    Write(t, m.kind == "SAC" ? "gaussian" : "deterministic",
          ReadAll(tmp / "manifest.txt") + std::string(1, '\0') + ReadAll(tmp / "policy.f32"));
  }
  fs::remove_all(tmp);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  g_out = argv[1];
  TransitionBatches();
  SampleRequests();
  PriorityUpdates();
  Weights();
  EpisodeReports();
  InsertCredits();
  Statuses();
  Snapshots();
  Checkpoints();
  return 0;
}
