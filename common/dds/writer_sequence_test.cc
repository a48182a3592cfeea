#include "common/dds/writer_sequence.h"

#include <gtest/gtest.h>

namespace dtd3::dds {
namespace {

TEST(WriterSequenceTest, AResentReportIsADuplicate) {
  WriterSequence seq;
  EXPECT_TRUE(seq.Offer(1, 0));
  EXPECT_TRUE(seq.Offer(1, 1));
  EXPECT_TRUE(seq.Offer(1, 2));
  // The writer re-sends its history after a rematch.
  EXPECT_FALSE(seq.Offer(1, 1));
  EXPECT_FALSE(seq.Offer(1, 2));
  EXPECT_TRUE(seq.Offer(1, 3));
  EXPECT_EQ(seq.duplicates(), 2u);
}

TEST(WriterSequenceTest, AnotherWritersNumbersCannotMoveAWritersState) {
  WriterSequence seq;
  EXPECT_TRUE(seq.Offer(1, 5));
  // A second writer (claiming the same actor id, say) far ahead.
  EXPECT_TRUE(seq.Offer(2, 1000000));
  EXPECT_TRUE(seq.Offer(2, 1u << 21));
  for (uint64_t n = 6; n < 20; ++n) EXPECT_TRUE(seq.Offer(1, n)) << n;
  EXPECT_EQ(seq.duplicates(), 0u) << "writer 1's later reports are not duplicates of writer 2's numbers";
}

TEST(WriterSequenceTest, StateIsBoundedByDroppingTheLongestSilentWriter) {
  WriterSequence seq(3);
  seq.Offer(1, 10);
  seq.Offer(2, 10);
  seq.Offer(3, 10);
  seq.Offer(1, 11);  // 2 is now the longest silent
  seq.Offer(4, 10);  // drops 2
  EXPECT_EQ(seq.writers(), 3u);
  EXPECT_TRUE(seq.Offer(2, 5)) << "a dropped writer starts afresh";
  EXPECT_FALSE(seq.Offer(1, 11)) << "a kept writer keeps its state";
}

}  // namespace
}  // namespace dtd3::dds
