#include "replay_server/replay_bench.h"

#include <chrono>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/util/check.h"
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
  Table table(config, shape);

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

}  // namespace dtd3::replay
