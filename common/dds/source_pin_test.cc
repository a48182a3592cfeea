#include "common/dds/source_pin.h"

#include <gtest/gtest.h>

namespace dtd3::dds {
namespace {

using namespace std::chrono_literals;
using Verdict = SourcePin::Verdict;

TEST(SourcePinTest, TheFirstWriterIsPinnedAndAnotherIsRefusedWhileItIsLive) {
  SourcePin pin(1000ms);
  const std::chrono::nanoseconds t0 = 10s;
  EXPECT_EQ(pin.Offer(7, t0), Verdict::kNewlyPinned);
  EXPECT_EQ(pin.Offer(7, t0 + 20ms), Verdict::kPinned);
  // A forger speaking between the genuine sender's samples, for a long time:
  // never taken while the genuine one goes on.
  for (int i = 1; i <= 500; ++i) {
    EXPECT_EQ(pin.Offer(9, t0 + i * 20ms + 5ms), Verdict::kOtherWriter) << i;
    EXPECT_EQ(pin.Offer(7, t0 + (i + 1) * 20ms), Verdict::kPinned) << i;
  }
  EXPECT_EQ(pin.refused(), 500u);
  EXPECT_EQ(pin.takeovers(), 0u);
  EXPECT_EQ(pin.pinned(), 7u);
}

TEST(SourcePinTest, ANewWriterTakesOverOnlyAfterThePinnedOneFellSilent) {
  SourcePin pin(1000ms);
  const std::chrono::nanoseconds t0 = 10s;
  pin.Offer(7, t0);
  EXPECT_EQ(pin.Offer(8, t0 + 999ms), Verdict::kOtherWriter) << "silent for less than takeover_after";
  EXPECT_EQ(pin.Offer(8, t0 + 1000ms), Verdict::kNewlyPinned) << "the restarted sender's new writer";
  EXPECT_EQ(pin.takeovers(), 1u);
  EXPECT_EQ(pin.Offer(7, t0 + 1010ms), Verdict::kOtherWriter) << "the old writer does not take it back at once";
  EXPECT_EQ(pin.Offer(8, t0 + 1020ms), Verdict::kPinned);
}

TEST(SourcePinTest, RefusedSamplesDoNotKeepAPinAlive) {
  SourcePin pin(1000ms);
  const std::chrono::nanoseconds t0 = 10s;
  pin.Offer(7, t0);
  for (int i = 1; i < 50; ++i) EXPECT_EQ(pin.Offer(9, t0 + i * 10ms), Verdict::kOtherWriter);
  // Only the pinned writer's own samples count as it being live.
  EXPECT_EQ(pin.Offer(8, t0 + 1001ms), Verdict::kNewlyPinned);
}

TEST(HeldSamplesTest, ATakingOverWriterGetsItsRefusedSamplesBackInOrderAndTheRestAreDropped) {
  HeldSamples<int> held(3);
  held.Hold(8, 1);
  held.Hold(9, 100);
  held.Hold(8, 2);
  held.Hold(8, 3);  // the oldest (8, 1) goes: three at most
  EXPECT_EQ(held.size(), 3u);
  EXPECT_EQ(held.Release(8), (std::vector<int>{2, 3}));
  EXPECT_EQ(held.size(), 0u) << "writer 9's sample is dropped with the release";
  EXPECT_TRUE(held.Release(9).empty());
}

}  // namespace
}  // namespace dtd3::dds
