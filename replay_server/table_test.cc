#include "replay_server/table.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "replay_server/replay_config.h"
#include "replay_server/selectors/prioritized_selector.h"

namespace dtd3::replay {
namespace {

using std::chrono::milliseconds;
constexpr milliseconds kNoWait(0);
constexpr milliseconds kShort(50);
constexpr milliseconds kLong(10000);
const TransitionShape kShape{5, 3};

ReplayConfig MakeConfig(ReplayConfig::Sampler sampler, int64_t capacity, double alpha = 0.6) {
  ReplayConfig config;
  config.set_sampler(sampler);
  config.set_capacity(capacity);
  config.set_alpha(alpha);
  config.set_min_size_to_sample(1);
  config.set_samples_per_insert(0.0);
  config.set_seed(17);
  return config;
}

TableOptions Options(bool rate_limit_inserts, Key first_key) {
  TableOptions options;
  options.rate_limit_inserts = rate_limit_inserts;
  options.first_key = first_key;
  return options;
}

// Every field of item `id` is a function of id, exactly representable in a
// float, so a sampled row can be checked field by field.
void FillItem(TransitionBatch* b, int64_t i, int64_t id) {
  const TransitionShape& s = b->shape();
  const float base = static_cast<float>(id % 100000);
  for (int j = 0; j < s.obs_dim; ++j) {
    b->obs[i * s.obs_dim + j] = base + 0.25f * j;
    b->next_obs[i * s.obs_dim + j] = base + 0.25f * j + 0.125f;
  }
  for (int j = 0; j < s.act_dim; ++j) b->action[i * s.act_dim + j] = -base - 0.5f * j;
  b->reward[i] = 0.5f * static_cast<float>(id % 1000);
  b->cost[i] = static_cast<float>(id % 7);
  b->terminated[i] = id % 3 == 0;
  b->truncated[i] = id % 5 == 0;
  b->actor_id[i] = static_cast<int32_t>(id % 97);
  b->policy_version[i] = id;
}

TransitionBatch MakeItems(int64_t n, int64_t first_id, TransitionShape shape = kShape) {
  TransitionBatch batch(n, shape);
  for (int64_t i = 0; i < n; ++i) FillItem(&batch, i, first_id + i);
  return batch;
}

// Checks row i of a sample against the item with policy_version = id.
::testing::AssertionResult RowMatchesItem(const TransitionBatch& got, int64_t i) {
  const int64_t id = got.policy_version[i];
  TransitionBatch want = MakeItems(1, id, got.shape());
  const TransitionShape& s = got.shape();
  for (int j = 0; j < s.obs_dim; ++j) {
    if (got.obs[i * s.obs_dim + j] != want.obs[j] || got.next_obs[i * s.obs_dim + j] != want.next_obs[j]) {
      return ::testing::AssertionFailure() << "row " << i << " id " << id << " obs[" << j << "]";
    }
  }
  for (int j = 0; j < s.act_dim; ++j) {
    if (got.action[i * s.act_dim + j] != want.action[j]) return ::testing::AssertionFailure() << "action " << id;
  }
  if (got.reward[i] != want.reward[0] || got.cost[i] != want.cost[0] || got.terminated[i] != want.terminated[0] ||
      got.truncated[i] != want.truncated[0] || got.actor_id[i] != want.actor_id[0]) {
    return ::testing::AssertionFailure() << "scalars of id " << id;
  }
  return ::testing::AssertionSuccess();
}

Status Insert(Table& table, const TransitionBatch& items, std::vector<Key>* keys = nullptr,
              const double* priorities = nullptr) {
  std::vector<Key> local(items.size());
  Status st = table.InsertBatch(items.Span(), priorities, kNoWait, local.data());
  if (keys) *keys = local;
  return st;
}

TEST(TableTest, KeysAreUniqueAndTheOldestItemsAreEvictedFirst) {
  Table table(TablePartsFrom(MakeConfig(ReplayConfig::UNIFORM, 4)), kShape,
              Options(/*rate_limit_inserts=*/false, /*first_key=*/1000));
  std::vector<Key> a, b;
  ASSERT_TRUE(Insert(table, MakeItems(3, 0), &a).ok());
  ASSERT_TRUE(Insert(table, MakeItems(4, 3), &b).ok());  // wraps around the ring
  EXPECT_EQ(a, (std::vector<Key>{1000, 1001, 1002}));
  EXPECT_EQ(b, (std::vector<Key>{1003, 1004, 1005, 1006}));
  for (Key k = 1000; k < 1003; ++k) EXPECT_FALSE(table.Contains(k)) << k;
  for (Key k = 1003; k < 1007; ++k) EXPECT_TRUE(table.Contains(k)) << k;
  EXPECT_FALSE(table.Contains(1007));
  EXPECT_FALSE(table.Contains(999));
  const TableStats stats = table.Stats();
  EXPECT_EQ(stats.size, 4);
  EXPECT_EQ(stats.inserts, 7);
  EXPECT_EQ(stats.evictions, 3);
  EXPECT_EQ(stats.next_key, 1007u);

  // Only the four newest items come back, each with its own data and key.
  SampleBuffers out(64, kShape);
  ASSERT_TRUE(table.SampleBatch(64, kNoWait, out.Output()).ok());
  std::set<int64_t> seen;
  for (int i = 0; i < 64; ++i) {
    const int64_t id = out.transitions.policy_version[i];
    EXPECT_GE(id, 3);
    EXPECT_EQ(out.keys[i], static_cast<Key>(1000 + id));
    EXPECT_TRUE(RowMatchesItem(out.transitions, i));
    seen.insert(id);
  }
  EXPECT_EQ(seen.size(), 4u);
}

TEST(TableTest, InsertThenSampleRoundTripsEveryField) {
  const TransitionShape shape{44, 2};
  Table table(TablePartsFrom(MakeConfig(ReplayConfig::UNIFORM, 100)), shape);
  ASSERT_TRUE(Insert(table, MakeItems(10, 500, shape)).ok());
  SampleBuffers out(200, shape);
  ASSERT_TRUE(table.SampleBatch(200, kNoWait, out.Output()).ok());
  for (int i = 0; i < 200; ++i) {
    ASSERT_TRUE(RowMatchesItem(out.transitions, i));
    EXPECT_EQ(out.keys[i], static_cast<Key>(out.transitions.policy_version[i] - 500));
    EXPECT_DOUBLE_EQ(out.probabilities[i], 0.1);
    EXPECT_EQ(out.weights[i], 1.0f);  // uniform: N * P = 1
  }
}

TEST(TableTest, StalePriorityUpdatesAreIgnoredAndCounted) {
  ReplayConfig config = MakeConfig(ReplayConfig::PRIORITIZED, 4, /*alpha=*/1.0);
  config.set_priority_eps(0.5);
  Table table(TablePartsFrom(config), kShape);
  ASSERT_TRUE(Insert(table, MakeItems(4, 0)).ok());
  ASSERT_TRUE(Insert(table, MakeItems(2, 4)).ok());  // keys 0..5, 2..5 live
  const std::vector<Key> keys = {0, 1, 2, 5, 99};
  const std::vector<double> td = {7.0, 7.0, -3.0, 1.5, 7.0};
  int64_t stale = -1;
  ASSERT_TRUE(table.UpdatePriorities(keys.data(), td.data(), 5, &stale).ok());
  EXPECT_EQ(stale, 3);  // 0 and 1 overwritten, 99 never issued
  const TableStats stats = table.Stats();
  EXPECT_EQ(stats.stale_priority_updates, 3);
  EXPECT_EQ(stats.priority_updates, 2);
  // Priorities now: key 2 -> |-3| + 0.5, key 5 -> 1.5 + 0.5, keys 3, 4 -> 1.
  const double total = 3.5 + 2.0 + 1.0 + 1.0;
  EXPECT_DOUBLE_EQ(table.Probability(2), 3.5 / total);
  EXPECT_DOUBLE_EQ(table.Probability(5), 2.0 / total);
  EXPECT_DOUBLE_EQ(table.Probability(3), 1.0 / total);
  EXPECT_EQ(table.Probability(0), 0.0);
  EXPECT_EQ(stats.max_priority, 3.5);
}

TEST(TableTest, ImportanceWeightsMatchAHandComputedExample) {
  // alpha 0.5, priorities 1, 4, 9, 16 -> p^alpha = 1, 2, 3, 4, P = k / 10,
  // N = 4, beta 0.5: w_k = (0.4 k)^-0.5, divided by the batch's largest w.
  ReplayConfig config = MakeConfig(ReplayConfig::PRIORITIZED, 4, /*alpha=*/0.5);
  config.set_beta_start(0.5);
  config.set_beta_end(0.5);
  Table table(TablePartsFrom(config), kShape);
  const std::vector<double> priorities = {1.0, 4.0, 9.0, 16.0};
  ASSERT_TRUE(Insert(table, MakeItems(4, 0), nullptr, priorities.data()).ok());
  SampleBuffers out(32, kShape);
  ASSERT_TRUE(table.SampleBatch(32, kNoWait, out.Output()).ok());
  double max_w = 0.0;
  for (int i = 0; i < 32; ++i) max_w = std::max(max_w, std::pow(0.4 * (out.keys[i] + 1), -0.5));
  std::set<Key> seen;
  for (int i = 0; i < 32; ++i) {
    const Key k = out.keys[i];
    seen.insert(k);
    EXPECT_DOUBLE_EQ(out.probabilities[i], (k + 1) / 10.0);
    EXPECT_FLOAT_EQ(out.weights[i], static_cast<float>(std::pow(0.4 * (k + 1), -0.5) / max_w));
  }
  ASSERT_TRUE(seen.count(0)) << "seed 17 draws key 0 in 32 draws; the max weight is then item 0's";
  EXPECT_EQ(*std::max_element(out.weights.begin(), out.weights.end()), 1.0f);
  // A batch of one always has weight 1.
  ASSERT_TRUE(table.SampleBatch(1, kNoWait, out.Output()).ok());
  EXPECT_EQ(out.weights[0], 1.0f);
}

TEST(TableTest, BetaAnnealsLinearlyOverSampledItems) {
  ReplayConfig config = MakeConfig(ReplayConfig::PRIORITIZED, 2, /*alpha=*/1.0);
  config.set_beta_start(0.4);
  config.set_beta_end(1.0);
  config.set_beta_anneal_samples(100);
  Table table(TablePartsFrom(config), kShape);
  const std::vector<double> priorities = {1.0, 4.0};  // P = 0.2, 0.8; N P = 0.4, 1.6
  ASSERT_TRUE(Insert(table, MakeItems(2, 0), nullptr, priorities.data()).ok());
  EXPECT_DOUBLE_EQ(table.Stats().beta, 0.4);
  SampleBuffers out(25, kShape);
  for (int b = 0; b < 2; ++b) ASSERT_TRUE(table.SampleBatch(25, kNoWait, out.Output()).ok());
  EXPECT_DOUBLE_EQ(table.Stats().beta, 0.7);
  // This batch is drawn at beta 0.7: the p = 4 item weighs (1.6 / 0.4)^-0.7.
  ASSERT_TRUE(table.SampleBatch(25, kNoWait, out.Output()).ok());
  std::set<Key> seen(out.keys.begin(), out.keys.end());
  ASSERT_EQ(seen.size(), 2u) << "seed 17 draws both items";
  for (int i = 0; i < 25; ++i) {
    EXPECT_FLOAT_EQ(out.weights[i], out.keys[i] == 0 ? 1.0f : static_cast<float>(std::pow(4.0, -0.7)));
  }
  for (int b = 0; b < 3; ++b) ASSERT_TRUE(table.SampleBatch(25, kNoWait, out.Output()).ok());
  EXPECT_DOUBLE_EQ(table.Stats().beta, 1.0);  // 150 samples: clamped at beta_end
}

TEST(TableTest, NewItemsGetTheMaxPriorityOfPresentItems) {
  Table table(TablePartsFrom(MakeConfig(ReplayConfig::PRIORITIZED, 3, /*alpha=*/1.0)), kShape);
  EXPECT_EQ(table.Stats().max_priority, 1.0);        // empty
  ASSERT_TRUE(Insert(table, MakeItems(1, 0)).ok());  // key 0 at 1.0
  const Key k0 = 0;
  const double td0 = 5.0;
  ASSERT_TRUE(table.UpdatePriorities(&k0, &td0, 1).ok());  // 5 + 1e-6
  ASSERT_TRUE(Insert(table, MakeItems(1, 1)).ok());        // key 1 at the max
  EXPECT_DOUBLE_EQ(table.Probability(1), 0.5);
  const double given = 2.0;
  ASSERT_TRUE(Insert(table, MakeItems(1, 2), nullptr, &given).ok());  // key 2 at 2
  EXPECT_NEAR(table.Probability(2), 2.0 / 12.000002, 1e-12);
  ASSERT_TRUE(Insert(table, MakeItems(2, 3)).ok());  // evicts keys 0 and 1 (the 5s)
  // Both new items took the max from before the batch (5 + 1e-6); after it,
  // the max is theirs.
  EXPECT_DOUBLE_EQ(table.Stats().max_priority, 5.0 + 1e-6);
  const std::vector<Key> keys = {3, 4};
  const std::vector<double> td = {0.0, 0.0};
  ASSERT_TRUE(table.UpdatePriorities(keys.data(), td.data(), 2).ok());
  EXPECT_DOUBLE_EQ(table.Stats().max_priority, 2.0);  // decreases are tracked
}

// The finite check tests whole blocks of 256 floats first and then the
// rest one by one: a bad value in the first block, in a later block and in
// the tail past the last whole block is each found at its own index.
TEST(TableTest, ANonFiniteValueIsFoundInAWholeBlockOrInTheTail) {
  Table table(TablePartsFrom(MakeConfig(ReplayConfig::UNIFORM, 256)), kShape);
  const int64_t n = 200;  // n * obs_dim floats: whole blocks, then a tail
  ASSERT_GT(n * kShape.obs_dim, 2 * 256 + 1);
  const int64_t floats = n * kShape.obs_dim;
  for (const int64_t at : {int64_t{5}, int64_t{300}, floats - 1}) {
    for (const float bad : {std::nanf(""), INFINITY, -INFINITY}) {
      TransitionBatch items = MakeItems(n, 0);
      items.obs[at] = bad;
      const Status st = Insert(table, items);
      std::ostringstream want;
      want << "transitions[" << at / kShape.obs_dim << "].obs[" << at % kShape.obs_dim << "] (" << bad
           << ") must be finite";
      EXPECT_EQ(st.message(), want.str()) << "at " << at;
    }
  }
  EXPECT_EQ(table.Stats().size, 0) << "every bad batch was refused whole";
  EXPECT_TRUE(Insert(table, MakeItems(n, 0)).ok()) << "the same batch without the bad value is stored";
}

TEST(TableTest, BadInputIsRejectedWholeNamedAndCounted) {
  Table table(TablePartsFrom(MakeConfig(ReplayConfig::PRIORITIZED, 4)), kShape);
  TransitionBatch items = MakeItems(3, 0);
  items.next_obs[1 * kShape.obs_dim + 2] = std::nanf("");
  Status st = Insert(table, items);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(st.message(), "transitions[1].next_obs[2] (nan) must be finite");

  items = MakeItems(3, 0);
  items.reward[2] = INFINITY;
  EXPECT_EQ(Insert(table, items).message(), "transitions[2].reward (inf) must be finite");
  items = MakeItems(3, 0);
  items.truncated[0] = 2;
  EXPECT_EQ(Insert(table, items).message(), "transitions[0].truncated (2) must be 0 or 1");
  const std::vector<double> bad_priorities = {1.0, -1.0, 1.0};
  EXPECT_EQ(Insert(table, MakeItems(3, 0), nullptr, bad_priorities.data()).message(),
            "priorities[1] (-1) must be finite and >= 0");
  EXPECT_NE(Insert(table, MakeItems(2, 0, {4, 3})).message().find("obs_dim 4"), std::string::npos);
  EXPECT_EQ(Insert(table, MakeItems(5, 0)).message(), "transitions size (5) must be <= replay.capacity (4)");

  TableStats stats = table.Stats();
  EXPECT_EQ(stats.size, 0);
  EXPECT_EQ(stats.inserts, 0);
  EXPECT_EQ(stats.rejected_inserts, 3 + 3 + 3 + 3 + 2 + 5);

  ASSERT_TRUE(Insert(table, MakeItems(2, 0)).ok());
  const std::vector<Key> keys = {0, 1};
  const std::vector<double> td = {1.0, std::nan("")};
  st = table.UpdatePriorities(keys.data(), td.data(), 2);
  EXPECT_EQ(st.message(), "td_errors[1] (nan) must be finite");
  EXPECT_EQ(table.Stats().rejected_priority_updates, 2);
  EXPECT_EQ(table.Stats().priority_updates, 0);  // not even key 0

  SampleBuffers out(4, kShape);
  EXPECT_EQ(table.SampleBatch(0, kNoWait, out.Output()).message(), "batch_size (0) must be > 0");
  EXPECT_EQ(table.SampleBatch(5, kNoWait, out.Output()).code(), StatusCode::kInvalidArgument);
}

TEST(TableTest, SampleWaitsForMinSizeAndCloseWakesWaiters) {
  ReplayConfig config = MakeConfig(ReplayConfig::PRIORITIZED, 100);
  config.set_min_size_to_sample(5);
  Table table(TablePartsFrom(config), kShape);
  SampleBuffers out(8, kShape);
  ASSERT_TRUE(Insert(table, MakeItems(4, 0)).ok());
  EXPECT_EQ(table.SampleBatch(8, kShort, out.Output()).code(), StatusCode::kDeadlineExceeded);

  auto sampler = std::async(std::launch::async, [&] { return table.SampleBatch(8, kLong, out.Output()); });
  EXPECT_EQ(sampler.wait_for(kShort), std::future_status::timeout) << "4 < min size 5: must wait";
  ASSERT_TRUE(Insert(table, MakeItems(1, 4)).ok());
  ASSERT_EQ(sampler.wait_for(kLong), std::future_status::ready) << "the 5th insert must wake it";
  EXPECT_TRUE(sampler.get().ok());

  // Close: a waiter on an empty table is woken with kCancelled.
  Table empty(TablePartsFrom(config), kShape);
  SampleBuffers out2(8, kShape);
  auto waiter = std::async(std::launch::async, [&] { return empty.SampleBatch(8, kLong, out2.Output()); });
  EXPECT_EQ(waiter.wait_for(kShort), std::future_status::timeout);
  empty.Close();
  ASSERT_EQ(waiter.wait_for(kLong), std::future_status::ready);
  EXPECT_EQ(waiter.get().code(), StatusCode::kCancelled);
  EXPECT_EQ(Insert(empty, MakeItems(1, 0)).code(), StatusCode::kCancelled);
  EXPECT_TRUE(empty.Stats().closed);
}

TEST(TableTest, RateLimitedInsertsWaitForTheLearner) {
  ReplayConfig config = MakeConfig(ReplayConfig::UNIFORM, 100);
  config.set_min_size_to_sample(2);
  config.set_samples_per_insert(1.0);
  config.set_samples_per_insert_error_buffer(1.0);  // diff in [1, 3]
  Table table(TablePartsFrom(config), kShape, Options(/*rate_limit_inserts=*/true, /*first_key=*/0));
  ASSERT_TRUE(Insert(table, MakeItems(2, 0)).ok());  // free up to min size
  ASSERT_TRUE(Insert(table, MakeItems(1, 2)).ok());  // diff 3
  TransitionBatch one = MakeItems(1, 3);
  EXPECT_EQ(table.InsertBatch(one.Span(), nullptr, kShort, nullptr).code(), StatusCode::kDeadlineExceeded);
  auto actor = std::async(std::launch::async, [&] { return table.InsertBatch(one.Span(), nullptr, kLong, nullptr); });
  EXPECT_EQ(actor.wait_for(kShort), std::future_status::timeout);
  SampleBuffers out(1, kShape);
  ASSERT_TRUE(table.SampleBatch(1, kNoWait, out.Output()).ok());  // diff 2
  ASSERT_EQ(actor.wait_for(kLong), std::future_status::ready);
  EXPECT_TRUE(actor.get().ok());
  EXPECT_EQ(table.Stats().inserts, 4);
  // The learner may not run ahead either: diff 4 - 1 = 3; two more samples
  // reach min_diff 1, a third would pass it.
  SampleBuffers two(2, kShape);
  EXPECT_TRUE(table.SampleBatch(2, kNoWait, two.Output()).ok());
  EXPECT_EQ(table.SampleBatch(1, kShort, out.Output()).code(), StatusCode::kDeadlineExceeded);
  SampleBuffers three(3, kShape);
  EXPECT_NE(table.SampleBatch(3, kNoWait, three.Output()).message().find("2 * replay.samples_per_insert_error_buffer"),
            std::string::npos);
}

TEST(TableTest, ConcurrentInsertSampleAndUpdateKeepInvariants) {
  constexpr int kInserters = 2, kSamplers = 2, kBatches = 300, kBatchSize = 16;
  constexpr int64_t kCapacity = 1000;
  Table table(TablePartsFrom(MakeConfig(ReplayConfig::PRIORITIZED, kCapacity)), kShape);
  std::vector<std::vector<Key>> inserted(kInserters);
  std::atomic<int> inserters_running{kInserters};
  std::atomic<int64_t> sampled{0}, updates{0}, bad_rows{0};

  std::vector<std::thread> threads;
  for (int t = 0; t < kInserters; ++t) {
    threads.emplace_back([&, t] {
      std::vector<Key> keys(kBatchSize);
      for (int b = 0; b < kBatches; ++b) {
        TransitionBatch items = MakeItems(kBatchSize, t * 1000000 + b * kBatchSize);
        ASSERT_TRUE(table.InsertBatch(items.Span(), nullptr, kNoWait, keys.data()).ok());
        inserted[t].insert(inserted[t].end(), keys.begin(), keys.end());
      }
      --inserters_running;
    });
  }
  for (int t = 0; t < kSamplers; ++t) {
    threads.emplace_back([&, t] {
      SampleBuffers out(32, kShape);
      std::vector<double> td(32);
      for (int i = 0; i < 32; ++i) td[i] = 0.1 * (i + t);
      while (inserters_running > 0) {
        Status st = table.SampleBatch(32, kLong, out.Output());
        ASSERT_TRUE(st.ok()) << st;
        sampled += 32;
        for (int i = 0; i < 32; ++i) bad_rows += !RowMatchesItem(out.transitions, i);
        ASSERT_TRUE(table.UpdatePriorities(out.keys.data(), td.data(), 32).ok());
        updates += 32;
      }
    });
  }
  for (std::thread& th : threads) th.join();

  std::set<Key> all;
  for (const auto& keys : inserted) all.insert(keys.begin(), keys.end());
  EXPECT_EQ(all.size(), static_cast<size_t>(kInserters * kBatches * kBatchSize)) << "keys must be unique";
  EXPECT_EQ(bad_rows, 0) << "a sampled row mixed two items";
  const TableStats stats = table.Stats();
  EXPECT_EQ(stats.inserts, kInserters * kBatches * kBatchSize);
  EXPECT_EQ(stats.size, kCapacity);
  EXPECT_EQ(stats.evictions, stats.inserts - kCapacity);
  EXPECT_EQ(stats.samples, sampled.load());
  EXPECT_EQ(stats.priority_updates + stats.stale_priority_updates, updates.load());
  EXPECT_EQ(stats.next_key, static_cast<Key>(stats.inserts));
  for (Key k = stats.next_key - kCapacity; k < stats.next_key; ++k) ASSERT_TRUE(table.Contains(k));
}

// A table is made of its parts, not of a configuration: a hand-built
// selector, rate limiter and sampling settings are what it uses.
TEST(TableTest, TakesItsPartsWithoutAConfiguration) {
  TableParts parts;
  parts.capacity = 4;
  parts.selector = std::make_unique<PrioritizedSelector>(4, /*alpha=*/1.0);
  parts.limiter.min_size_to_sample = 2;
  parts.limiter.min_diff = -std::numeric_limits<double>::infinity();
  parts.limiter.max_diff = std::numeric_limits<double>::infinity();
  parts.sampling.priority_eps = 0.5;
  Table table(std::move(parts), kShape);
  EXPECT_TRUE(table.prioritized());
  EXPECT_EQ(table.alpha(), 1.0);
  EXPECT_EQ(table.capacity(), 4);
  ASSERT_TRUE(Insert(table, MakeItems(1, 0)).ok());
  SampleBuffers out(1, kShape);
  EXPECT_EQ(table.SampleBatch(1, kNoWait, out.Output()).code(), StatusCode::kDeadlineExceeded)
      << "min_size_to_sample 2 holds one item back";
  ASSERT_TRUE(Insert(table, MakeItems(1, 1)).ok());
  const std::vector<Key> keys = {0, 1};
  const std::vector<double> td = {1.5, 0.5};  // p = |td| + 0.5: 2 and 1
  ASSERT_TRUE(table.UpdatePriorities(keys.data(), td.data(), 2).ok());
  EXPECT_DOUBLE_EQ(table.Probability(0), 2.0 / 3.0);
  EXPECT_TRUE(table.SampleBatch(1, kNoWait, out.Output()).ok());
}

TEST(TableDeathTest, PartsWithoutASelectorOrWithABadSettingAreABug) {
  TableParts none = TablePartsFrom(MakeConfig(ReplayConfig::UNIFORM, 10));
  none.selector.reset();
  EXPECT_DEATH(Table(std::move(none), kShape), "a table needs an empty selector");
  TableParts eps = TablePartsFrom(MakeConfig(ReplayConfig::UNIFORM, 10));
  eps.sampling.priority_eps = 0.0;
  EXPECT_DEATH(Table(std::move(eps), kShape), "priority_eps 0");
}

// The service validates the configuration first (ValidateReplayConfig);
// a table built from a bad one is a bug, and says which field.
TEST(TableDeathTest, AnInvalidConfigIsABugNamingTheField) {
  ReplayConfig config = MakeConfig(ReplayConfig::PRIORITIZED, 0);
  EXPECT_EQ(ValidateReplayConfig(config).message(), "replay.capacity (0) must be in [1, 2^31 - 1]");
  EXPECT_DEATH(Table(TablePartsFrom(config), kShape), "replay.capacity \\(0\\) must be in \\[1, 2\\^31 - 1\\]");
  EXPECT_DEATH(Table(TablePartsFrom(MakeConfig(ReplayConfig::UNIFORM, 10)), TransitionShape{0, 2}),
               "must have positive dims");
}

}  // namespace
}  // namespace dtd3::replay
