#include "replay_server/rate_limiter.h"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <limits>
#include <thread>

#include "replay_server/replay_config.h"

namespace dtd3::replay {
namespace {

using std::chrono::milliseconds;
using Lock = RateLimiter::Lock;

// Long enough for a sampler thread to start waiting and for "not ready yet"
// to mean something; the tests never rely on it for correctness of the
// "done" step, which waits up to kLong.
constexpr milliseconds kShort(50);
constexpr milliseconds kLong(10000);

RateLimiter::Params Ratio(double spi, int64_t min_size, double error_buffer) {
  ReplayConfig config;
  config.set_samples_per_insert(spi);
  config.set_min_size_to_sample(min_size);
  config.set_samples_per_insert_error_buffer(error_buffer);
  return RateLimiterParamsFrom(config);
}

TEST(RateLimiterTest, ParamsFromConfigFollowReverb) {
  const RateLimiter::Params p = Ratio(4.0, 100, 50.0);
  EXPECT_EQ(p.min_diff, 4.0 * 100 - 50.0);
  EXPECT_EQ(p.max_diff, 4.0 * 100 + 50.0);
  const RateLimiter::Params unlimited = Ratio(0.0, 100, 50.0);
  EXPECT_EQ(unlimited.min_diff, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(unlimited.max_diff, std::numeric_limits<double>::infinity());
}

TEST(RateLimiterTest, MinSizeIsRespected) {
  util::Mutex mu;
  RateLimiter limiter(&mu, Ratio(0.0, 10, 0.0));
  Lock lock(mu);
  limiter.RecordInserts(lock, 9);
  EXPECT_FALSE(limiter.CanSample(lock, 1));
  limiter.RecordInserts(lock, 1);
  EXPECT_TRUE(limiter.CanSample(lock, 1));
  limiter.RecordDeletes(lock, 1);  // evictions shrink the size again
  EXPECT_FALSE(limiter.CanSample(lock, 1));
}

TEST(RateLimiterTest, UnlimitedRatioNeverBlocksInsertsAndAllowsAnySampling) {
  util::Mutex mu;
  RateLimiter limiter(&mu, Ratio(0.0, 1, 0.0));
  Lock lock(mu);
  EXPECT_TRUE(limiter.CanInsert(lock, 1000000));
  limiter.RecordInserts(lock, 1);
  limiter.RecordSamples(lock, 1000000000);
  EXPECT_TRUE(limiter.CanSample(lock, 1000000));
  EXPECT_TRUE(limiter.CanInsert(lock, 1));
}

TEST(RateLimiterTest, SamplesStayWithinTheErrorBufferOfTheRatio) {
  // spi 2, min size 10, buffer 5: min_diff 15, max_diff 25.
  util::Mutex mu;
  RateLimiter limiter(&mu, Ratio(2.0, 10, 5.0));
  Lock lock(mu);
  EXPECT_TRUE(limiter.CanInsert(lock, 10));  // filling up to min size is free
  limiter.RecordInserts(lock, 10);           // diff 20
  EXPECT_TRUE(limiter.CanSample(lock, 5));   // 20 - 5 >= 15
  EXPECT_FALSE(limiter.CanSample(lock, 6));
  EXPECT_TRUE(limiter.CanInsert(lock, 2));   // 24 <= 25
  EXPECT_FALSE(limiter.CanInsert(lock, 3));  // 26 > 25
  limiter.RecordSamples(lock, 5);            // diff 15
  EXPECT_FALSE(limiter.CanSample(lock, 1));
  EXPECT_TRUE(limiter.CanInsert(lock, 5));  // 25
  EXPECT_EQ(limiter.Diff(lock), 15.0);
}

TEST(RateLimiterTest, InsertHeadroomIsTheLargestBatchCanInsertAdmits) {
  util::Mutex mu;
  RateLimiter limiter(&mu, Ratio(2.0, 10, 5.0));  // max_diff 25
  Lock lock(mu);
  EXPECT_EQ(limiter.InsertHeadroom(lock), 12);  // 12 * 2 = 24 <= 25, and 12 > the free fill of 10
  limiter.RecordInserts(lock, 12);              // diff 24
  EXPECT_EQ(limiter.InsertHeadroom(lock), 0);
  EXPECT_FALSE(limiter.CanInsert(lock, 1));
  limiter.RecordSamples(lock, 7);  // diff 17: room for 4 more (25)
  EXPECT_EQ(limiter.InsertHeadroom(lock), 4);
  EXPECT_TRUE(limiter.CanInsert(lock, 4));
  EXPECT_FALSE(limiter.CanInsert(lock, 5));
  RateLimiter unlimited(&mu, Ratio(0.0, 10, 5.0));
  EXPECT_EQ(unlimited.InsertHeadroom(lock), RateLimiter::kUnlimited);
}

TEST(RateLimiterTest, AwaitCanSampleTimesOutWhenAheadThenSucceedsAfterInserts) {
  util::Mutex mu;
  RateLimiter limiter(&mu, Ratio(1.0, 2, 1.0));  // min_diff 1, max_diff 3
  {
    Lock lock(mu);
    limiter.RecordInserts(lock, 2);  // diff 2: one sample allowed
    ASSERT_TRUE(limiter.AwaitCanSample(lock, 1, kShort).ok());
    limiter.RecordSamples(lock, 1);  // diff 1: the sampler is ahead
    const Status st = limiter.AwaitCanSample(lock, 1, kShort);
    EXPECT_EQ(st.code(), StatusCode::kDeadlineExceeded) << st;
    EXPECT_EQ(limiter.AwaitCanSample(lock, 1, milliseconds(0)).code(), StatusCode::kDeadlineExceeded);
  }
  // A waiting sampler: first "not yet", then "done" after an insert.
  std::promise<void> started;
  auto result = std::async(std::launch::async, [&] {
    Lock lock(mu);
    started.set_value();
    Status st = limiter.AwaitCanSample(lock, 1, kLong);
    if (st.ok()) limiter.RecordSamples(lock, 1);
    return st;
  });
  started.get_future().wait();
  EXPECT_EQ(result.wait_for(kShort), std::future_status::timeout) << "sampler must wait while ahead";
  {
    Lock lock(mu);
    limiter.RecordInserts(lock, 1);  // diff 2
  }
  ASSERT_EQ(result.wait_for(kLong), std::future_status::ready) << "insert must wake the sampler";
  EXPECT_TRUE(result.get().ok());
  Lock lock(mu);
  EXPECT_EQ(limiter.Diff(lock), 1.0);
}

TEST(RateLimiterTest, AwaitCanInsertBlocksWhenInsertsAreAheadThenSucceedsAfterSamples) {
  util::Mutex mu;
  RateLimiter limiter(&mu, Ratio(1.0, 2, 1.0));  // max_diff 3
  {
    Lock lock(mu);
    limiter.RecordInserts(lock, 3);  // diff 3: the next insert would make 4
    EXPECT_FALSE(limiter.CanInsert(lock, 1));
  }
  auto result = std::async(std::launch::async, [&] {
    Lock lock(mu);
    return limiter.AwaitCanInsert(lock, 1, kLong);
  });
  EXPECT_EQ(result.wait_for(kShort), std::future_status::timeout);
  {
    Lock lock(mu);
    limiter.RecordSamples(lock, 1);  // diff 2
  }
  ASSERT_EQ(result.wait_for(kLong), std::future_status::ready);
  EXPECT_TRUE(result.get().ok());
}

TEST(RateLimiterTest, CancelWakesEveryWaiterWithCancelled) {
  util::Mutex mu;
  RateLimiter limiter(&mu, Ratio(1.0, 5, 1.0));  // min_diff 4, max_diff 6
  {
    Lock lock(mu);
    limiter.RecordInserts(lock, 6);  // diff 6: the next insert is blocked
    limiter.RecordSamples(lock, 6);  // diff 0 < min_diff 4: sampling blocked too
  }
  auto sampler = std::async(std::launch::async, [&] {
    Lock lock(mu);
    return limiter.AwaitCanSample(lock, 1, kLong);
  });
  auto sampler2 = std::async(std::launch::async, [&] {
    Lock lock(mu);
    return limiter.AwaitCanSample(lock, 3, kLong);
  });
  EXPECT_EQ(sampler.wait_for(kShort), std::future_status::timeout);
  {
    Lock lock(mu);
    limiter.Cancel(lock);
  }
  ASSERT_EQ(sampler.wait_for(kLong), std::future_status::ready);
  ASSERT_EQ(sampler2.wait_for(kLong), std::future_status::ready);
  EXPECT_EQ(sampler.get().code(), StatusCode::kCancelled);
  EXPECT_EQ(sampler2.get().code(), StatusCode::kCancelled);
  Lock lock(mu);
  EXPECT_TRUE(limiter.cancelled(lock));
  // Later calls return at once, even when the condition holds.
  EXPECT_EQ(limiter.AwaitCanInsert(lock, 1, kLong).code(), StatusCode::kCancelled);
}

TEST(RateLimiterDeathTest, RequiresTheTableMutex) {
  util::Mutex mu, other;
  RateLimiter limiter(&mu, Ratio(0.0, 1, 0.0));
  EXPECT_DEATH(
      {
        Lock lock(other);
        limiter.CanSample(lock, 1);
      },
      "table mutex");
  EXPECT_DEATH(
      {
        Lock lock(mu);
        lock.unlock();  // a lock on the right mutex that no longer holds it
        limiter.RecordInserts(lock, 1);
      },
      "table mutex");
}

}  // namespace
}  // namespace dtd3::replay
