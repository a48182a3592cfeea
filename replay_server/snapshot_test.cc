#include "replay_server/snapshot.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace dtd3::replay {
namespace {

using std::chrono::milliseconds;
constexpr milliseconds kNoWait(0);
const TransitionShape kShape{5, 3};
constexpr uint64_t kLayoutHash = 0x1234abcd5678ef01ull;

ReplayConfig MakeConfig(ReplayConfig::Sampler sampler, int64_t capacity) {
  ReplayConfig config;
  config.set_sampler(sampler);
  config.set_capacity(capacity);
  config.set_alpha(0.6);
  config.set_min_size_to_sample(1);
  config.set_samples_per_insert(0.0);
  config.set_seed(17);
  return config;
}

SnapshotExpectation Expect(const ReplayConfig& config) {
  return {kLayoutHash, kShape, config.capacity(), config.sampler(), config.alpha()};
}

// Items whose every field is a function of `id` (and differs between ids).
TransitionBatch Items(int64_t n, int64_t first_id) {
  TransitionBatch b(n, kShape);
  for (int64_t i = 0; i < n; ++i) {
    const int64_t id = first_id + i;
    for (int j = 0; j < kShape.obs_dim; ++j) {
      b.obs[i * kShape.obs_dim + j] = static_cast<float>(id) + 0.25f * j;
      b.next_obs[i * kShape.obs_dim + j] = static_cast<float>(id) - 0.25f * j;
    }
    for (int j = 0; j < kShape.act_dim; ++j) b.action[i * kShape.act_dim + j] = 0.5f * static_cast<float>(j - id);
    b.reward[i] = 0.125f * static_cast<float>(id);
    b.cost[i] = static_cast<float>(id % 3);
    b.terminated[i] = id % 4 == 0;
    b.truncated[i] = id % 5 == 0;
    b.actor_id[i] = static_cast<int32_t>(id % 7);
    b.policy_version[i] = id;
  }
  return b;
}

// A fresh directory under the test temp dir, removed at the end.
class SnapshotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (std::filesystem::temp_directory_path() /
            ("dtd3_snapshot_test_" + std::to_string(getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    std::filesystem::remove_all(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string File() const { return dir_ + "/" + kSnapshotFileName; }

  // A table with wrapped-around contents, spread priorities and some samples.
  static void Fill(Table* table, int64_t n) {
    for (int64_t done = 0; done < n; done += 10) {
      ASSERT_TRUE(table->InsertBatch(Items(10, done).Span(), nullptr, kNoWait, nullptr).ok());
    }
    const TableStats s = table->Stats();
    std::vector<Key> keys;
    std::vector<double> td;
    for (Key k = s.next_key - s.size; k < s.next_key; k += 3) {
      keys.push_back(k);
      td.push_back(0.01 * static_cast<double>(k % 97));
    }
    ASSERT_TRUE(table->UpdatePriorities(keys.data(), td.data(), static_cast<int64_t>(keys.size())).ok());
    SampleBuffers buffers(16, kShape);
    for (int i = 0; i < 5; ++i) ASSERT_TRUE(table->SampleBatch(16, kNoWait, buffers.Output()).ok());
  }

  static SnapshotContents Snapshot(Table* table) {
    SnapshotContents c;
    c.layout_hash = kLayoutHash;
    c.created_unix_ns = 42;
    table->Export(&c.table);
    c.senders = {{0, 11, 5}, {3, 12, 900}};
    c.sequence_gaps = 4;
    return c;
  }

  std::string dir_;
};

class SnapshotRoundTripTest : public SnapshotTest, public ::testing::WithParamInterface<ReplayConfig::Sampler> {};

// A table restored from disk is the same table: the same stats, and the same
// calls give bit-identical results (keys, weights, probabilities, items).
TEST_P(SnapshotRoundTripTest, RestoredTableContinuesExactlyAsTheOriginal) {
  const ReplayConfig config = MakeConfig(GetParam(), 64);
  Table original(TablePartsFrom(config), kShape, TableOptions{false, 1000});
  Fill(&original, 150);  // wrapped: 150 inserts into 64 slots
  const SnapshotContents written = Snapshot(&original);
  ASSERT_EQ(written.table.size, 64);
  SnapshotWriteStats ws;
  ASSERT_TRUE(WriteSnapshot(dir_, written, &ws).ok());
  EXPECT_EQ(static_cast<int64_t>(std::filesystem::file_size(File())), ws.bytes);
  EXPECT_FALSE(std::filesystem::exists(File() + ".tmp"));

  SnapshotContents read;
  const Status st = ReadSnapshot(dir_, Expect(config), &read);
  ASSERT_TRUE(st.ok()) << st;
  EXPECT_EQ(read.created_unix_ns, 42u);
  EXPECT_EQ(read.senders, written.senders);
  EXPECT_EQ(read.sequence_gaps, 4u);
  Table restored(TablePartsFrom(config), kShape, TableOptions{false, 999999});  // its own first key is overridden
  ASSERT_TRUE(restored.Restore(read.table).ok());

  const TableStats a = original.Stats(), b = restored.Stats();
  EXPECT_EQ(a.size, b.size);
  EXPECT_EQ(a.inserts, b.inserts);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.evictions, b.evictions);
  EXPECT_EQ(a.priority_updates, b.priority_updates);
  EXPECT_EQ(a.next_key, b.next_key);
  EXPECT_EQ(a.beta, b.beta);
  EXPECT_EQ(a.max_priority, b.max_priority);
  EXPECT_EQ(a.rate_limiter_diff, b.rate_limiter_diff);
  for (Key k = a.next_key - 70; k < a.next_key; ++k) {
    EXPECT_EQ(original.Contains(k), restored.Contains(k)) << k;
    EXPECT_EQ(original.Probability(k), restored.Probability(k)) << k;
  }

  SampleBuffers out_a(32, kShape), out_b(32, kShape);
  for (int round = 0; round < 4; ++round) {
    ASSERT_TRUE(original.SampleBatch(32, kNoWait, out_a.Output()).ok());
    ASSERT_TRUE(restored.SampleBatch(32, kNoWait, out_b.Output()).ok());
    EXPECT_EQ(out_a.keys, out_b.keys) << "round " << round;
    EXPECT_EQ(out_a.weights, out_b.weights);
    EXPECT_EQ(out_a.probabilities, out_b.probabilities);
    EXPECT_EQ(out_a.transitions.obs, out_b.transitions.obs);
    EXPECT_EQ(out_a.transitions.action, out_b.transitions.action);
    EXPECT_EQ(out_a.transitions.reward, out_b.transitions.reward);
    EXPECT_EQ(out_a.transitions.cost, out_b.transitions.cost);
    EXPECT_EQ(out_a.transitions.next_obs, out_b.transitions.next_obs);
    EXPECT_EQ(out_a.transitions.terminated, out_b.transitions.terminated);
    EXPECT_EQ(out_a.transitions.truncated, out_b.transitions.truncated);
    EXPECT_EQ(out_a.transitions.actor_id, out_b.transitions.actor_id);
    EXPECT_EQ(out_a.transitions.policy_version, out_b.transitions.policy_version);
    // Then the same updates and inserts on both.
    std::vector<double> td(32);
    for (int i = 0; i < 32; ++i) td[i] = 0.1 * (i + round);
    ASSERT_TRUE(original.UpdatePriorities(out_a.keys.data(), td.data(), 32).ok());
    ASSERT_TRUE(restored.UpdatePriorities(out_b.keys.data(), td.data(), 32).ok());
    std::vector<Key> keys_a(10), keys_b(10);
    ASSERT_TRUE(original.InsertBatch(Items(10, 5000 + round * 10).Span(), nullptr, kNoWait, keys_a.data()).ok());
    ASSERT_TRUE(restored.InsertBatch(Items(10, 5000 + round * 10).Span(), nullptr, kNoWait, keys_b.data()).ok());
    EXPECT_EQ(keys_a, keys_b);
  }
}

INSTANTIATE_TEST_SUITE_P(Samplers, SnapshotRoundTripTest,
                         ::testing::Values(ReplayConfig::UNIFORM, ReplayConfig::PRIORITIZED),
                         [](const ::testing::TestParamInfo<ReplayConfig::Sampler>& info) {
                           return std::string(ReplayConfig::Sampler_Name(info.param));
                         });

TEST_F(SnapshotTest, EmptyTableRoundTrips) {
  const ReplayConfig config = MakeConfig(ReplayConfig::PRIORITIZED, 16);
  Table table(TablePartsFrom(config), kShape);
  ASSERT_TRUE(WriteSnapshot(dir_, Snapshot(&table)).ok());
  SnapshotContents read;
  ASSERT_TRUE(ReadSnapshot(dir_, Expect(config), &read).ok());
  Table restored(TablePartsFrom(config), kShape);
  ASSERT_TRUE(restored.Restore(read.table).ok());
  EXPECT_EQ(restored.Stats().size, 0);
  EXPECT_EQ(restored.Stats().next_key, table.Stats().next_key);
}

// Inserts and priority updates that run while Export copies chunk by chunk
// (here between every two chunks) do not leak into the copy: it is the
// table at the instant of capture.
TEST_F(SnapshotTest, ExportIsTheStateAtOneInstantWhileWritersGoOn) {
  constexpr int64_t kCapacity = 20000;
  const ReplayConfig config = MakeConfig(ReplayConfig::PRIORITIZED, kCapacity);
  Table table(TablePartsFrom(config), kShape, TableOptions{false, 0});
  for (int64_t done = 0; done < kCapacity; done += 100) {
    ASSERT_TRUE(table.InsertBatch(Items(100, done).Span(), nullptr, kNoWait, nullptr).ok());
  }
  // Priority of key k: 1 + k % 13, before the capture.
  {
    std::vector<Key> keys(kCapacity);
    std::vector<double> td(kCapacity);
    for (int64_t k = 0; k < kCapacity; ++k) {
      keys[k] = static_cast<Key>(k);
      td[k] = 1.0 + static_cast<double>(k % 13);
    }
    ASSERT_TRUE(table.UpdatePriorities(keys.data(), td.data(), kCapacity).ok());
  }
  // Between chunks: overwrite the oldest slots (some not copied yet) and
  // re-prioritise live slots all over the ring.
  int64_t round = 0;
  // Inserts of 150 per chunk of 100 run ahead of the copy and overwrite
  // slots it has not reached.
  auto write = [&] {
    const int64_t first_id = kCapacity + round * 150;
    ASSERT_TRUE(table.InsertBatch(Items(150, first_id).Span(), nullptr, kNoWait, nullptr).ok());
    const Key next = static_cast<Key>(first_id + 150);
    std::vector<Key> keys;
    std::vector<double> td;
    for (int64_t i = 0; i < 50; ++i) {
      keys.push_back(next - kCapacity + static_cast<Key>((round * 397 + i * 131) % kCapacity));
      td.push_back(1000.0);
    }
    ASSERT_TRUE(table.UpdatePriorities(keys.data(), td.data(), 50).ok());
    ++round;
  };
  TableState state;
  const ExportStats stats = table.Export(&state, {}, /*chunk_slots=*/100, write);
  EXPECT_EQ(round, kCapacity / 100 - 1);
  RecordProperty("copied_by_writers", std::to_string(stats.copied_by_writers));
  EXPECT_GT(stats.copied_by_writers, 5000);  // the writes hit uncopied slots
  EXPECT_EQ(stats.lock_holds, 1 + kCapacity / 100);
  ASSERT_EQ(state.size, kCapacity);
  ASSERT_EQ(state.next_key, static_cast<Key>(kCapacity));
  // Slot s held the item with id s (keys 0 .. capacity-1 fill slots in order).
  for (int64_t s = 0; s < kCapacity; ++s) {
    ASSERT_EQ(state.items.policy_version[s], s) << "slot " << s;
    ASSERT_EQ(state.items.obs[s * kShape.obs_dim + 1], static_cast<float>(s) + 0.25f) << "slot " << s;
    ASSERT_EQ(state.priorities[s], 1.0 + static_cast<double>(s % 13) + config.priority_eps()) << "slot " << s;
  }
  // And the live table has the writes.
  EXPECT_EQ(table.Stats().inserts, kCapacity + 150 * round);
}

TEST_F(SnapshotTest, ACorruptByteIsRefused) {
  const ReplayConfig config = MakeConfig(ReplayConfig::PRIORITIZED, 64);
  Table table(TablePartsFrom(config), kShape);
  Fill(&table, 100);
  ASSERT_TRUE(WriteSnapshot(dir_, Snapshot(&table)).ok());
  const auto size = std::filesystem::file_size(File());
  auto flip = [&](uint64_t offset) {
    std::fstream f(File(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(offset));
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(c ^ 0x10);
    f.seekp(static_cast<std::streamoff>(offset));
    f.write(&c, 1);
  };
  SnapshotContents read;
  // A byte in the last block (priorities), then put back; one in the header.
  flip(size - 3);
  Status st = ReadSnapshot(dir_, Expect(config), &read);
  EXPECT_EQ(st.code(), StatusCode::kDataLoss) << st;
  EXPECT_NE(st.message().find("checksum mismatch in block 'priority'"), std::string::npos) << st;
  flip(size - 3);
  ASSERT_TRUE(ReadSnapshot(dir_, Expect(config), &read).ok());
  flip(20);
  st = ReadSnapshot(dir_, Expect(config), &read);
  EXPECT_EQ(st.code(), StatusCode::kDataLoss) << st;
  EXPECT_NE(st.message().find("header"), std::string::npos) << st;
  flip(20);
  flip(2);  // the magic
  st = ReadSnapshot(dir_, Expect(config), &read);
  EXPECT_EQ(st.code(), StatusCode::kDataLoss) << st;
  EXPECT_NE(st.message().find("not a replay snapshot"), std::string::npos) << st;
}

TEST_F(SnapshotTest, ATruncatedOrOverlongFileIsRefused) {
  const ReplayConfig config = MakeConfig(ReplayConfig::UNIFORM, 64);
  Table table(TablePartsFrom(config), kShape);
  Fill(&table, 100);
  ASSERT_TRUE(WriteSnapshot(dir_, Snapshot(&table)).ok());
  const auto size = std::filesystem::file_size(File());
  SnapshotContents read;
  for (uint64_t keep : {size - 1, size / 2, uint64_t{30}, uint64_t{10}, uint64_t{0}}) {
    ASSERT_TRUE(WriteSnapshot(dir_, Snapshot(&table)).ok());
    std::filesystem::resize_file(File(), keep);
    const Status st = ReadSnapshot(dir_, Expect(config), &read);
    EXPECT_EQ(st.code(), StatusCode::kDataLoss) << keep << ": " << st;
    EXPECT_NE(st.message().find("truncated"), std::string::npos) << keep << ": " << st;
  }
  ASSERT_TRUE(WriteSnapshot(dir_, Snapshot(&table)).ok());
  std::ofstream(File(), std::ios::app | std::ios::binary) << "x";
  const Status st = ReadSnapshot(dir_, Expect(config), &read);
  EXPECT_EQ(st.code(), StatusCode::kDataLoss) << st;
  EXPECT_NE(st.message().find("after its last block"), std::string::npos) << st;
}

TEST_F(SnapshotTest, AnotherTablesSnapshotIsRefusedNamingTheMismatch) {
  const ReplayConfig config = MakeConfig(ReplayConfig::PRIORITIZED, 64);
  Table table(TablePartsFrom(config), kShape);
  Fill(&table, 30);
  ASSERT_TRUE(WriteSnapshot(dir_, Snapshot(&table)).ok());
  struct Case {
    const char* field;
    SnapshotExpectation expect;
  };
  SnapshotExpectation base = Expect(config);
  std::vector<Case> cases;
  cases.push_back({"transition layout hash", base});
  cases.back().expect.layout_hash ^= 1;
  cases.push_back({"obs_dim", base});
  cases.back().expect.shape.obs_dim = 6;
  cases.push_back({"replay.capacity (64) != this server's (128)", base});
  cases.back().expect.capacity = 128;
  cases.push_back({"replay.sampler (PRIORITIZED) != this server's (UNIFORM)", base});
  cases.back().expect.sampler = ReplayConfig::UNIFORM;
  cases.push_back({"replay.alpha", base});
  cases.back().expect.alpha = 0.7;
  for (const Case& c : cases) {
    SnapshotContents read;
    const Status st = ReadSnapshot(dir_, c.expect, &read);
    EXPECT_EQ(st.code(), StatusCode::kFailedPrecondition) << c.field << ": " << st;
    EXPECT_NE(st.message().find(c.field), std::string::npos) << st;
  }
  SnapshotContents read;
  EXPECT_TRUE(ReadSnapshot(dir_, base, &read).ok());
}

TEST_F(SnapshotTest, NoSnapshotIsNotFoundAndANewOneReplacesTheOld) {
  const ReplayConfig config = MakeConfig(ReplayConfig::UNIFORM, 64);
  SnapshotContents read;
  EXPECT_EQ(ReadSnapshot(dir_, Expect(config), &read).code(), StatusCode::kNotFound);
  Table table(TablePartsFrom(config), kShape);
  Fill(&table, 20);
  ASSERT_TRUE(WriteSnapshot(dir_, Snapshot(&table)).ok());
  std::ofstream(File() + ".tmp") << "a half-written snapshot of a crashed server";  // ignored, overwritten
  Fill(&table, 20);
  ASSERT_TRUE(WriteSnapshot(dir_, Snapshot(&table)).ok());
  ASSERT_TRUE(ReadSnapshot(dir_, Expect(config), &read).ok());
  EXPECT_EQ(read.table.size, 40);
  EXPECT_FALSE(std::filesystem::exists(File() + ".tmp"));
}

TEST_F(SnapshotTest, RestoreRefusesAUsedTableAndAnInconsistentState) {
  const ReplayConfig config = MakeConfig(ReplayConfig::PRIORITIZED, 64);
  Table table(TablePartsFrom(config), kShape);
  Fill(&table, 100);
  TableState state;
  table.Export(&state);
  EXPECT_EQ(table.Restore(state).code(), StatusCode::kFailedPrecondition);  // not fresh

  auto refused = [&](TableState bad, const std::string& why) {
    Table fresh(TablePartsFrom(config), kShape);
    const Status st = fresh.Restore(bad);
    EXPECT_FALSE(st.ok()) << why;
    EXPECT_NE(st.message().find(why), std::string::npos) << st;
    EXPECT_EQ(fresh.Stats().size, 0) << "half-loaded";
  };
  TableState bad = state;
  bad.head = 3;
  bad.next_key += 1;
  refused(bad, "next_key");
  bad = state;
  bad.counters.evictions += 1;
  refused(bad, "counters");
  bad = state;
  bad.limiter.deletes += 1;
  refused(bad, "rate limiter counters");
  bad = state;
  bad.priorities[5] = -1.0;
  refused(bad, "priorities[5]");
  bad = state;
  bad.items.obs[7] = std::nanf("");
  refused(bad, "obs");
  bad = state;
  bad.rng_state = "not numbers";
  refused(bad, "rng_state");
  Table other(TablePartsFrom(MakeConfig(ReplayConfig::PRIORITIZED, 65)), kShape);
  EXPECT_EQ(other.Restore(state).code(), StatusCode::kFailedPrecondition);
}

TEST(SequenceTrackerSnapshotTest, ExportRestoreContinuesTheSequences) {
  SequenceTracker a;
  a.Commit(1, 7, 0);
  a.Commit(1, 7, 1);
  a.Commit(2, 9, 4);  // joined late: a gap of 4
  SequenceTracker b;
  b.Restore(a.Export(), a.gaps());
  EXPECT_EQ(b.gaps(), 4u);
  EXPECT_EQ(b.senders(), 2u);
  EXPECT_EQ(b.Check(1, 7, 2).verdict, SequenceTracker::Verdict::kOk);
  EXPECT_EQ(b.Check(1, 7, 1).verdict, SequenceTracker::Verdict::kDuplicate);
  const SequenceTracker::Result gap = b.Check(2, 9, 8);  // 5, 6, 7 lost while down
  EXPECT_EQ(gap.verdict, SequenceTracker::Verdict::kGap);
  EXPECT_EQ(gap.missing, 3u);
}

}  // namespace
}  // namespace dtd3::replay
