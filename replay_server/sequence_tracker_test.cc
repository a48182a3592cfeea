#include "replay_server/sequence_tracker.h"

#include <gtest/gtest.h>

namespace dtd3::replay {
namespace {

using V = SequenceTracker::Verdict;

TEST(SequenceTrackerTest, InOrderHasNoGaps) {
  SequenceTracker t;
  for (uint64_t s = 0; s < 100; ++s) EXPECT_EQ(t.Check(1, 7, s).verdict, V::kOk);
  EXPECT_EQ(t.gaps(), 0u);
}

TEST(SequenceTrackerTest, JumpIsAGapOfTheMissingCount) {
  SequenceTracker t;
  t.Check(1, 7, 0);
  const auto r = t.Check(1, 7, 5);
  EXPECT_EQ(r.verdict, V::kGap);
  EXPECT_EQ(r.missing, 4u);
  EXPECT_EQ(t.Check(1, 7, 6).verdict, V::kOk);
  EXPECT_EQ(t.gaps(), 4u);
}

TEST(SequenceTrackerTest, DuplicateOrBackwardsIsImpossible) {
  SequenceTracker t;
  t.Check(1, 7, 0);
  t.Check(1, 7, 1);
  EXPECT_EQ(t.Check(1, 7, 1).verdict, V::kImpossible);
  EXPECT_EQ(t.Check(1, 7, 0).verdict, V::kImpossible);
  EXPECT_EQ(t.Check(1, 7, 2).verdict, V::kOk);  // state not disturbed
}

TEST(SequenceTrackerTest, SendersAndIncarnationsAreSeparate) {
  SequenceTracker t;
  t.Check(1, 7, 0);
  t.Check(1, 7, 1);
  EXPECT_EQ(t.Check(2, 7, 0).verdict, V::kOk);
  EXPECT_EQ(t.Check(1, 8, 0).verdict, V::kOk);  // restarted actor 1
  EXPECT_EQ(t.senders(), 3u);
  EXPECT_EQ(t.Check(3, 1, 3).verdict, V::kGap);  // joined late
  EXPECT_EQ(t.gaps(), 3u);
}

}  // namespace
}  // namespace dtd3::replay
