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

}  // namespace
}  // namespace dtd3::replay
