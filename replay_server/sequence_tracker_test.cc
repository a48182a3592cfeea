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

// The attack of docs/SECURITY.md, "Sender identity": a second DDS writer
// claims the genuine actor's id and incarnation with numbers far ahead.
TEST(SequenceTrackerTest, ASecondWriterWithTheSameClaimCannotMoveTheOwnersState) {
  constexpr uint64_t kGenuine = 11, kForger = 22;
  SequenceTracker t;
  for (uint64_t s = 0; s < 5; ++s) t.Commit(0, 7, s, kGenuine);
  uint64_t forger = kForger;
  for (uint64_t jump : {uint64_t{1000000}, uint64_t{1} << 21}) {
    const SequenceTracker::Result forged = t.Check(0, 7, 4 + jump, forger);
    EXPECT_TRUE(forged.conflicting);
    EXPECT_TRUE(forged.first);
    EXPECT_FALSE(forged.rejected()) << "its own state: stored under it, labelled as a conflicting claim";
    t.Commit(0, 7, 4 + jump, forger++);
  }
  EXPECT_EQ(t.conflicting_writers(), 2u);
  EXPECT_EQ(t.gaps(), 0u) << "a conflicting writer's numbers are not the owner's gaps";
  // The genuine writer goes on exactly where it was.
  const SequenceTracker::Result next = t.Check(0, 7, 5, kGenuine);
  EXPECT_EQ(next.verdict, SequenceTracker::Verdict::kOk);
  EXPECT_FALSE(next.conflicting);
  EXPECT_FALSE(next.first);
  t.Commit(0, 7, 5, kGenuine);
  EXPECT_EQ(t.Check(0, 7, 5, kGenuine).verdict, SequenceTracker::Verdict::kDuplicate);
  // The forger's own numbers are tracked too: its replay is a duplicate.
  EXPECT_EQ(t.Check(0, 7, 4 + 1000000, kForger).verdict, SequenceTracker::Verdict::kDuplicate);
  // And a jump past its own last number is as implausible as for anyone.
  EXPECT_EQ(t.Check(0, 7, 4 + 1000000 + (uint64_t{1} << 21), kForger).verdict,
            SequenceTracker::Verdict::kImplausible);
  // Only the owner's state is exported.
  ASSERT_EQ(t.Export().size(), 1u);
  EXPECT_EQ(t.Export()[0].last_seq_no, 5u);
}

TEST(SequenceTrackerTest, AfterARestoreTheFirstWriterOwnsTheClaimAgain) {
  SequenceTracker a;
  for (uint64_t s = 0; s < 3; ++s) a.Commit(0, 7, s, 11);
  SequenceTracker b;
  b.Restore(a.Export(), a.gaps());
  // The same actor after the replay server's restart (its writer's key is
  // the reader's new view of it): it continues; another writer conflicts.
  EXPECT_EQ(b.Check(0, 7, 3, 33).verdict, SequenceTracker::Verdict::kOk);
  b.Commit(0, 7, 3, 33);
  EXPECT_TRUE(b.Check(0, 7, 4, 44).conflicting);
  EXPECT_FALSE(b.Check(0, 7, 4, 33).conflicting);
  // An unknown writer (0) is taken as the owner, as before writers were known.
  EXPECT_EQ(b.Check(0, 7, 3, 0).verdict, SequenceTracker::Verdict::kDuplicate);
}

TEST(SequenceTrackerDeathTest, CommittingARejectedNumberIsAProgrammingError) {
  SequenceTracker t;
  Store(&t, 1, 7, 3);
  EXPECT_DEATH(t.Commit(1, 7, 3), "rejected");
}

}  // namespace
}  // namespace dtd3::replay
