#include "actor/weights_version_gate.h"

#include <gtest/gtest.h>

namespace dtd3::actor {
namespace {

using D = WeightsVersionGate::Decision;

TEST(WeightsVersionGateTest, NewerVersionsAndNewerIncarnationsAreApplied) {
  WeightsVersionGate gate;
  EXPECT_EQ(gate.Offer(5, 1, 0.0), D::kApply);
  gate.Applied(5, 1, 0.0);
  EXPECT_EQ(gate.Offer(5, 2, 0.1), D::kApply);
  gate.Applied(5, 2, 0.1);
  EXPECT_EQ(gate.Offer(5, 2, 0.2), D::kAlreadyHave);
  EXPECT_EQ(gate.Offer(5, 1, 0.2), D::kAlreadyHave);
  EXPECT_EQ(gate.Offer(9, 1, 0.3), D::kApply) << "a restarted learner: its counter restarts";
  gate.Applied(9, 1, 0.3);
  EXPECT_EQ(gate.Offer(5, 3, 0.4), D::kDropOlder) << "a late message of the previous life";
}

// A forged bundle far ahead is applied once, then the genuine learner's
// live stream wins it back after follow_back_after_s.
TEST(WeightsVersionGateTest, AVersionThatRanAheadIsLeftForTheLiveStream) {
  for (const bool same_incarnation : {true, false}) {
    WeightsVersionGate gate(3.0);
    gate.Applied(5, 10, 0.0);
    const uint64_t forged_incarnation = same_incarnation ? 5 : 1000000;
    ASSERT_EQ(gate.Offer(forged_incarnation, 1000000, 1.0), D::kApply);
    gate.Applied(forged_incarnation, 1000000, 1.0);
    double t = 1.0;
    uint64_t v = 11;
    for (; t < 3.95; t += 0.05, ++v) {
      const D d = gate.Offer(5, v, t);
      EXPECT_TRUE(d == D::kAlreadyHave || d == D::kDropOlder) << "t " << t;
    }
    // 3 s after the forged one was applied, the live stream is followed.
    D d = D::kAlreadyHave;
    while (t < 4.2 && (d = gate.Offer(5, v, t)) != D::kFollowBack) {
      t += 0.05;
      ++v;
    }
    ASSERT_EQ(d, D::kFollowBack) << "same incarnation " << same_incarnation;
    EXPECT_GE(t, 4.0 - 1e-9);
    gate.Applied(5, v, t);
    EXPECT_EQ(gate.Offer(5, v + 1, t + 0.05), D::kApply);
  }
}

TEST(WeightsVersionGateTest, ALiveRunningStreamIsNeverLeftForAnOlderOne) {
  WeightsVersionGate gate(3.0);
  gate.Applied(9, 1, 0.0);
  uint64_t v = 1;
  for (double t = 0.05; t < 20; t += 0.05) {
    // The running learner keeps publishing; an old incarnation keeps
    // replaying its own increasing versions.
    EXPECT_EQ(gate.Offer(9, ++v, t), D::kApply);
    gate.Applied(9, v, t);
    EXPECT_EQ(gate.Offer(5, v, t), D::kDropOlder);
  }
}

TEST(WeightsVersionGateTest, OneRepeatedOldVersionIsNotALiveStream) {
  WeightsVersionGate gate(3.0);
  gate.Applied(9, 100, 0.0);
  for (double t = 0.1; t < 10; t += 0.1) EXPECT_EQ(gate.Offer(5, 7, t), D::kDropOlder);
}

}  // namespace
}  // namespace dtd3::actor
