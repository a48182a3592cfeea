#include "replay_server/sequence_tracker.h"

#include <gtest/gtest.h>

namespace dtd3::replay {
namespace {

using V = SequenceTracker::Verdict;

// What the replay service does with a batch it then stores.
SequenceTracker::Result Store(SequenceTracker* t, uint32_t actor, uint64_t incarnation, uint64_t seq) {
  const auto r = t->Check(actor, incarnation, seq);
  if (!r.rejected()) t->Commit(actor, incarnation, seq);
  return r;
}

TEST(SequenceTrackerTest, InOrderHasNoGaps) {
  SequenceTracker t;
  for (uint64_t s = 0; s < 100; ++s) EXPECT_EQ(Store(&t, 1, 7, s).verdict, V::kOk);
  EXPECT_EQ(t.gaps(), 0u);
}

TEST(SequenceTrackerTest, JumpIsAGapOfTheMissingCount) {
  SequenceTracker t;
  Store(&t, 1, 7, 0);
  const auto r = Store(&t, 1, 7, 5);
  EXPECT_EQ(r.verdict, V::kGap);
  EXPECT_EQ(r.missing, 4u);
  EXPECT_EQ(Store(&t, 1, 7, 6).verdict, V::kOk);
  EXPECT_EQ(t.gaps(), 4u);
}

TEST(SequenceTrackerTest, DuplicateOrBackwardsIsADuplicate) {
  SequenceTracker t;
  Store(&t, 1, 7, 0);
  Store(&t, 1, 7, 1);
  EXPECT_EQ(Store(&t, 1, 7, 1).verdict, V::kDuplicate);
  EXPECT_EQ(Store(&t, 1, 7, 0).verdict, V::kDuplicate);
  EXPECT_EQ(Store(&t, 1, 7, 2).verdict, V::kOk);  // state not disturbed
}

TEST(SequenceTrackerTest, SendersAndIncarnationsAreSeparate) {
  SequenceTracker t;
  Store(&t, 1, 7, 0);
  Store(&t, 1, 7, 1);
  EXPECT_EQ(Store(&t, 2, 7, 0).verdict, V::kOk);
  EXPECT_EQ(Store(&t, 1, 8, 0).verdict, V::kOk);  // restarted actor 1
  EXPECT_EQ(t.senders(), 3u);
  EXPECT_EQ(Store(&t, 3, 1, 3).verdict, V::kGap);  // joined late
  EXPECT_EQ(t.gaps(), 3u);
}

TEST(SequenceTrackerTest, CheckAloneMovesNothing) {
  // A batch that passes the sequence check but then fails validation is
  // never committed: the sender's next genuine batch is still in order, and
  // nothing is counted as missing.
  SequenceTracker t;
  Store(&t, 1, 7, 0);
  EXPECT_EQ(t.Check(1, 7, 1).verdict, V::kOk);  // ... rejected by value checks, not committed
  EXPECT_EQ(t.Check(9, 7, 4).verdict, V::kGap);  // an unknown sender, not committed either
  EXPECT_EQ(t.senders(), 1u);
  EXPECT_EQ(Store(&t, 1, 7, 1).verdict, V::kOk);
  EXPECT_EQ(t.gaps(), 0u);
}

TEST(SequenceTrackerTest, AnImplausibleJumpIsRejectedAndDoesNotLockTheSenderOut) {
  // Observed before: one forged batch far ahead counted a huge false gap and
  // made every later genuine batch "impossible".
  SequenceTracker t;
  Store(&t, 1, 7, 0);
  Store(&t, 1, 7, 1);
  EXPECT_EQ(Store(&t, 1, 7, 1 + SequenceTracker::kMaxJump + 1).verdict, V::kImplausible);
  EXPECT_EQ(Store(&t, 1, 7, 2).verdict, V::kOk);
  EXPECT_EQ(t.gaps(), 0u);
  EXPECT_EQ(Store(&t, 1, 7, 2 + SequenceTracker::kMaxJump).verdict, V::kGap);  // the largest plausible jump
}

TEST(SequenceTrackerDeathTest, CommittingARejectedNumberIsAProgrammingError) {
  SequenceTracker t;
  Store(&t, 1, 7, 3);
  EXPECT_DEATH(t.Commit(1, 7, 3), "rejected");
}

}  // namespace
}  // namespace dtd3::replay
