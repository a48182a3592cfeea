#include "replay_server/zeroed_allocator.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <fstream>

#include "replay_server/replay_config.h"
#include "replay_server/table.h"

namespace dtd3::replay {
namespace {

// Resident memory of this process, bytes (the second field of statm).
int64_t ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  int64_t size = 0, resident = 0;
  statm >> size >> resident;
  return resident * sysconf(_SC_PAGESIZE);
}

TEST(ZeroedAllocatorTest, AVectorIsZeroAndCopiesAndGrowsLikeStdVector) {
  ZeroedVector<float> v(1000);
  for (float x : v) ASSERT_EQ(x, 0.0f);
  v[3] = 2.5f;
  v.push_back(7.0f);  // reallocates: the old values move, the new one is written
  ASSERT_EQ(v.size(), 1001u);
  EXPECT_EQ(v[3], 2.5f);
  EXPECT_EQ(v[1000], 7.0f);
  ZeroedVector<int64_t> w(10, 4);
  for (int64_t x : w) EXPECT_EQ(x, 4);
  const ZeroedVector<float> copy = v;
  EXPECT_EQ(copy, v);
}

// The replay server's default table (1M transitions of the 72-value
// observation, ~600 MB of ring) takes memory as it fills, not at start.
TEST(ZeroedAllocatorTest, AnEmptyLargeTableLeavesItsRingUntouched) {
#if defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "ThreadSanitizer's calloc writes the zeros itself, touching every page";
#endif
  ReplayConfig config;
  config.set_capacity(1000000);
  const TransitionShape shape{72, 2};
  const int64_t ring_bytes = config.capacity() * shape.BytesPerTransition();
  ASSERT_GT(ring_bytes, 500LL << 20);
  const int64_t before = ResidentBytes();
  Table table(TablePartsFrom(config), shape);
  const int64_t grown = ResidentBytes() - before;
  EXPECT_LT(grown, ring_bytes / 4) << "resident memory grew by " << grown << " bytes for a ring of " << ring_bytes;
  EXPECT_EQ(table.Stats().size, 0);
}

// Mapping in a range of a large block keeps what is there and makes the
// range resident; a small (calloc) block is left alone.
TEST(ZeroedAllocatorTest, PrefaultMapsInARangeAndKeepsItsValues) {
#if defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "ThreadSanitizer's allocator maps memory its own way";
#endif
  const size_t n = (size_t{64} << 20) / sizeof(float);  // 64 MB: the mmap path
  ZeroedVector<float> v(n);
  v[5] = 1.5f;
  v[n / 2] = -2.0f;
  const int64_t before = ResidentBytes();
  ASSERT_TRUE(PrefaultZeroed(v, 0, n / 2 + 1));
  const int64_t grown = ResidentBytes() - before;
  EXPECT_GT(grown, int64_t{24} << 20) << "half of a 64 MB block was mapped in, but resident memory grew by " << grown;
  EXPECT_EQ(v[5], 1.5f);
  EXPECT_EQ(v[n / 2], -2.0f);
  EXPECT_EQ(v[n / 2 + 7], 0.0f);
  EXPECT_EQ(v[n - 1], 0.0f);
  ZeroedVector<float> small(100, 3.0f);
  EXPECT_TRUE(PrefaultZeroed(small, 0, 100));
  EXPECT_EQ(small[99], 3.0f);
  EXPECT_TRUE(PrefaultZeroed(v, n, n + 10)) << "an empty range is no work";
}

// MapInRing (the replay server's replay.prefault) makes the whole ring
// resident before the first insert, and the table works as before.
TEST(ZeroedAllocatorTest, MapInRingMakesTheRingResident) {
#if defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "ThreadSanitizer's allocator maps memory its own way";
#endif
  ReplayConfig config;
  config.set_capacity(200000);
  const TransitionShape shape{72, 2};
  Table table(TablePartsFrom(config), shape);
  const int64_t before = ResidentBytes();
  ASSERT_TRUE(table.MapInRing().ok());
  const int64_t grown = ResidentBytes() - before;
  EXPECT_GT(grown, table.RingBytes() * 9 / 10) << "ring of " << table.RingBytes() << " bytes";
  EXPECT_EQ(table.RingBytes(), config.capacity() * shape.BytesPerTransition());
  EXPECT_EQ(table.Stats().size, 0);
}

}  // namespace
}  // namespace dtd3::replay
