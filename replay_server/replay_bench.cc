#include "replay_server/replay_bench.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/util/check.h"
#include "replay_server/replay_config.h"
#include "replay_server/snapshot.h"
#include "replay_server/table.h"

namespace dtd3::replay {

namespace {

constexpr int kObsDim = 44;
constexpr int kActDim = 2;
constexpr int64_t kCapacity = 1000000;
constexpr int64_t kInsertBatch = 128;
constexpr int64_t kSampleBatch = 64;
constexpr int kPoolBatches = 64;  // distinct input batches, reused cyclically

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void PrintLine(std::ostream& out, const std::string& metric, double value, const std::string& unit,
               const std::string& extra = "") {
  std::ostringstream os;
  os.precision(6);
  os << "{\"bench\":\"replay_core\",\"metric\":\"" << metric << "\",\"value\":" << value << ",\"unit\":\"" << unit
     << "\",\"obs_dim\":" << kObsDim << ",\"act_dim\":" << kActDim << ",\"capacity\":" << kCapacity
     << ",\"sampler\":\"prioritized\"" << extra << "}";
  out << os.str() << "\n";
  out.flush();
}

// The same struct-of-arrays copies the table does, without any bookkeeping.
struct MemcpyRing {
  explicit MemcpyRing(TransitionShape shape) : ring(kCapacity, shape) {}
  void Copy(const TransitionSpan& in, int64_t from, int64_t slot, int64_t count) {
    const int64_t od = in.shape.obs_dim, ad = in.shape.act_dim;
    std::memcpy(&ring.obs[slot * od], in.obs + from * od, sizeof(float) * count * od);
    std::memcpy(&ring.action[slot * ad], in.action + from * ad, sizeof(float) * count * ad);
    std::memcpy(&ring.reward[slot], in.reward + from, sizeof(float) * count);
    std::memcpy(&ring.cost[slot], in.cost + from, sizeof(float) * count);
    std::memcpy(&ring.next_obs[slot * od], in.next_obs + from * od, sizeof(float) * count * od);
    std::memcpy(&ring.terminated[slot], in.terminated + from, count);
    std::memcpy(&ring.truncated[slot], in.truncated + from, count);
    std::memcpy(&ring.actor_id[slot], in.actor_id + from, sizeof(int32_t) * count);
    std::memcpy(&ring.policy_version[slot], in.policy_version + from, sizeof(int64_t) * count);
  }
  TransitionBatch ring;
};

}  // namespace

void RunReplayBench(std::ostream& out) {
  const TransitionShape shape{kObsDim, kActDim};
  ReplayConfig config;
  config.set_sampler(ReplayConfig::PRIORITIZED);
  config.set_capacity(kCapacity);
  config.set_min_size_to_sample(1);
  config.set_samples_per_insert(0.0);  // no rate limiting: measure the core
  Table table(TablePartsFrom(config), shape);

  std::mt19937_64 rng(1);
  std::uniform_real_distribution<float> value(-1.0f, 1.0f);
  std::vector<TransitionBatch> pool;
  for (int b = 0; b < kPoolBatches; ++b) {
    TransitionBatch batch(kInsertBatch, shape);
    for (auto* v : {&batch.obs, &batch.action, &batch.reward, &batch.cost, &batch.next_obs}) {
      for (float& x : *v) x = value(rng);
    }
    for (int64_t i = 0; i < kInsertBatch; ++i) {
      batch.terminated[i] = (i % 50 == 49);
      batch.policy_version[i] = b;
    }
    pool.push_back(std::move(batch));
  }
  std::vector<Key> keys(kInsertBatch);
  const int64_t batches = kCapacity / kInsertBatch;  // one capacity's worth
  const std::string insert_extra = ",\"batch\":" + std::to_string(kInsertBatch);

  // 1. Fill the empty table, then 2. insert another capacity's worth into the
  // full table (every insert evicts: the steady state of a running server).
  auto t0 = Clock::now();
  for (int64_t b = 0; b < batches; ++b) {
    Status st = table.InsertBatch(pool[b % kPoolBatches].Span(), nullptr, std::chrono::nanoseconds(0), keys.data());
    DTD3_CHECK(st.ok()) << st;
  }
  const double fill_rate = static_cast<double>(batches * kInsertBatch) / SecondsSince(t0);
  t0 = Clock::now();
  for (int64_t b = 0; b < batches; ++b) {
    Status st = table.InsertBatch(pool[b % kPoolBatches].Span(), nullptr, std::chrono::nanoseconds(0), keys.data());
    DTD3_CHECK(st.ok()) << st;
  }
  const double insert_rate = static_cast<double>(batches * kInsertBatch) / SecondsSince(t0);

  // Reference: the same bytes memcpy'd into a ring of the same layout, two
  // passes (the first touches the pages, the second is timed).
  MemcpyRing ring(shape);
  double memcpy_rate = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    t0 = Clock::now();
    for (int64_t b = 0; b < batches; ++b) {
      ring.Copy(pool[b % kPoolBatches].Span(), 0, (b * kInsertBatch) % kCapacity, kInsertBatch);
    }
    memcpy_rate = static_cast<double>(batches * kInsertBatch) / SecondsSince(t0);
  }
  PrintLine(out, "insert_fill_transitions_per_s", fill_rate, "transitions/s", insert_extra);
  PrintLine(out, "insert_transitions_per_s", insert_rate, "transitions/s", insert_extra);
  PrintLine(out, "insert_memcpy_reference_transitions_per_s", memcpy_rate, "transitions/s", insert_extra);
  PrintLine(out, "insert_vs_memcpy_ratio", insert_rate / memcpy_rate, "ratio", insert_extra);

  // 3. Sample batches of 64 from the full table; priorities spread out first
  // so the tree is not degenerate (all new items share the max priority).
  {
    std::vector<Key> all_keys(kInsertBatch);
    std::vector<double> td(kInsertBatch);
    std::exponential_distribution<double> td_dist(1.0);
    const Key first_live = table.Stats().next_key - kCapacity;
    for (Key k = first_live; k < first_live + kCapacity; k += kInsertBatch) {
      for (int64_t i = 0; i < kInsertBatch; ++i) {
        all_keys[i] = k + i;
        td[i] = td_dist(rng);
      }
      DTD3_CHECK(table.UpdatePriorities(all_keys.data(), td.data(), kInsertBatch).ok());
    }
  }
  SampleBuffers buffers(kSampleBatch, shape);
  const SampleOutput output = buffers.Output();
  const int64_t sample_batches = 20000;
  const std::string sample_extra = ",\"batch\":" + std::to_string(kSampleBatch);
  t0 = Clock::now();
  for (int64_t b = 0; b < sample_batches; ++b) {
    Status st = table.SampleBatch(kSampleBatch, std::chrono::nanoseconds(0), output);
    DTD3_CHECK(st.ok()) << st;
  }
  const double sample_rate = static_cast<double>(sample_batches * kSampleBatch) / SecondsSince(t0);

  // Reference: gather the same bytes from the same number of random slots.
  TransitionBatch gathered(kSampleBatch, shape);
  std::uniform_int_distribution<int64_t> slot_dist(0, kCapacity - 1);
  std::vector<int64_t> slots(sample_batches * kSampleBatch);
  for (int64_t& s : slots) s = slot_dist(rng);
  const TransitionSpan src = ring.ring.Span();
  t0 = Clock::now();
  for (int64_t b = 0; b < sample_batches; ++b) {
    for (int64_t i = 0; i < kSampleBatch; ++i) {
      const int64_t s = slots[b * kSampleBatch + i];
      std::memcpy(&gathered.obs[i * kObsDim], src.obs + s * kObsDim, sizeof(float) * kObsDim);
      std::memcpy(&gathered.action[i * kActDim], src.action + s * kActDim, sizeof(float) * kActDim);
      gathered.reward[i] = src.reward[s];
      gathered.cost[i] = src.cost[s];
      std::memcpy(&gathered.next_obs[i * kObsDim], src.next_obs + s * kObsDim, sizeof(float) * kObsDim);
      gathered.terminated[i] = src.terminated[s];
      gathered.truncated[i] = src.truncated[s];
      gathered.actor_id[i] = src.actor_id[s];
      gathered.policy_version[i] = src.policy_version[s];
    }
  }
  const double gather_rate = static_cast<double>(sample_batches * kSampleBatch) / SecondsSince(t0);
  volatile float sink = gathered.obs[0];  // keep the gather alive
  (void)sink;
  PrintLine(out, "sample_transitions_per_s", sample_rate, "transitions/s", sample_extra);
  PrintLine(out, "sample_batches_per_s", sample_rate / kSampleBatch, "batches/s", sample_extra);
  PrintLine(out, "sample_gather_reference_transitions_per_s", gather_rate, "transitions/s", sample_extra);
  PrintLine(out, "sample_vs_gather_ratio", sample_rate / gather_rate, "ratio", sample_extra);

  // 4. Priority updates for the keys of sampled batches.
  std::vector<double> td(kSampleBatch);
  std::exponential_distribution<double> td_dist(1.0);
  for (double& x : td) x = td_dist(rng);
  const int64_t update_batches = 20000;
  std::vector<Key> sampled(update_batches * kSampleBatch);
  for (int64_t b = 0; b < update_batches; ++b) {
    DTD3_CHECK(table.SampleBatch(kSampleBatch, std::chrono::nanoseconds(0), output).ok());
    std::copy(buffers.keys.begin(), buffers.keys.end(), sampled.begin() + b * kSampleBatch);
  }
  t0 = Clock::now();
  for (int64_t b = 0; b < update_batches; ++b) {
    DTD3_CHECK(table.UpdatePriorities(&sampled[b * kSampleBatch], td.data(), kSampleBatch).ok());
  }
  const double update_rate = static_cast<double>(update_batches * kSampleBatch) / SecondsSince(t0);
  PrintLine(out, "priority_updates_per_s", update_rate, "updates/s", sample_extra);
}

namespace {

// Longest call seen by a client thread, in ms, over a window it is told to
// measure.
struct Latency {
  std::atomic<double> max_ms{0.0};
  std::atomic<int64_t> calls{0};
  void Record(double ms) {
    calls.fetch_add(1, std::memory_order_relaxed);
    double seen = max_ms.load(std::memory_order_relaxed);
    while (ms > seen && !max_ms.compare_exchange_weak(seen, ms)) {
    }
  }
  void Reset() {
    max_ms.store(0.0);
    calls.store(0);
  }
};

}  // namespace

void RunReplaySnapshotBench(std::ostream& out) {
  const TransitionShape shape{kObsDim, kActDim};
  ReplayConfig config;
  config.set_sampler(ReplayConfig::PRIORITIZED);
  config.set_capacity(kCapacity);
  config.set_min_size_to_sample(1);
  config.set_samples_per_insert(0.0);
  Table table(TablePartsFrom(config), shape);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<float> value(-1.0f, 1.0f);
  TransitionBatch batch(kInsertBatch, shape);
  for (auto* v : {&batch.obs, &batch.action, &batch.reward, &batch.cost, &batch.next_obs}) {
    for (float& x : *v) x = value(rng);
  }
  for (int64_t b = 0; b < kCapacity / kInsertBatch + 1; ++b) {
    DTD3_CHECK(table.InsertBatch(batch.Span(), nullptr, std::chrono::nanoseconds(0), nullptr).ok());
  }

  // Clients: an inserter (evicting, as a full server does) and a sampler
  // that updates the priorities of what it sampled, each timing every call.
  std::atomic<bool> stop{false};
  Latency insert_latency, sample_latency;
  std::thread inserter([&] {
    while (!stop.load()) {
      const auto t0 = Clock::now();
      DTD3_CHECK(table.InsertBatch(batch.Span(), nullptr, std::chrono::nanoseconds(0), nullptr).ok());
      insert_latency.Record(SecondsSince(t0) * 1e3);
    }
  });
  std::thread sampler([&] {
    SampleBuffers buffers(kSampleBatch, shape);
    std::vector<double> td(kSampleBatch, 0.5);
    while (!stop.load()) {
      const auto t0 = Clock::now();
      DTD3_CHECK(table.SampleBatch(kSampleBatch, std::chrono::nanoseconds(0), buffers.Output()).ok());
      DTD3_CHECK(table.UpdatePriorities(buffers.keys.data(), td.data(), kSampleBatch).ok());
      sample_latency.Record(SecondsSince(t0) * 1e3);
    }
  });

  // Baseline window, then the snapshot window (export, then write).
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  insert_latency.Reset();
  sample_latency.Reset();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const double base_insert_ms = insert_latency.max_ms.load(), base_sample_ms = sample_latency.max_ms.load();
  const double base_calls_per_s = static_cast<double>(insert_latency.calls.load()) / 2.0;
  insert_latency.Reset();
  sample_latency.Reset();
  SnapshotContents contents;
  const auto t0 = Clock::now();
  const ExportStats es = table.Export(&contents.table);
  const double export_s = SecondsSince(t0);
  const double snap_insert_ms = insert_latency.max_ms.load(), snap_sample_ms = sample_latency.max_ms.load();
  const double snap_calls_per_s = static_cast<double>(insert_latency.calls.load()) / export_s;
  stop.store(true);
  inserter.join();
  sampler.join();

  const std::string dir =
      (std::filesystem::temp_directory_path() / ("dtd3_bench_snapshot_" + std::to_string(getpid()))).string();
  SnapshotWriteStats ws;
  const Status st = WriteSnapshot(dir, contents, &ws);
  DTD3_CHECK(st.ok()) << st;
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);

  const std::string extra = ",\"items\":" + std::to_string(es.items) + ",\"chunk_slots\":" +
                            std::to_string(Table::kExportChunkSlots);
  PrintLine(out, "snapshot_longest_table_stall_ms", es.longest_hold_ms, "ms", extra + ",\"target_ms\":5");
  PrintLine(out, "snapshot_mean_table_stall_ms", es.total_hold_ms / static_cast<double>(es.lock_holds), "ms", extra);
  PrintLine(out, "snapshot_export_ms", es.total_ms, "ms", extra + ",\"lock_holds\":" + std::to_string(es.lock_holds));
  PrintLine(out, "snapshot_slots_copied_on_write", static_cast<double>(es.copied_by_writers), "slots", extra);
  PrintLine(out, "snapshot_write_ms", ws.write_ms, "ms", extra + ",\"bytes\":" + std::to_string(ws.bytes));
  PrintLine(out, "insert_max_latency_ms_during_snapshot", snap_insert_ms, "ms",
            extra + ",\"without_snapshot_ms\":" + std::to_string(base_insert_ms));
  PrintLine(out, "sample_and_update_max_latency_ms_during_snapshot", snap_sample_ms, "ms",
            extra + ",\"without_snapshot_ms\":" + std::to_string(base_sample_ms));
  PrintLine(out, "insert_calls_per_s_during_snapshot", snap_calls_per_s, "calls/s",
            extra + ",\"without_snapshot\":" + std::to_string(base_calls_per_s));
}

}  // namespace dtd3::replay
