#include "replay_server/sender_registry.h"

#include <gtest/gtest.h>

namespace dtd3::replay {
namespace {

using Clock = SenderRegistry::Clock;
using std::chrono::milliseconds;

TEST(SenderRegistryTest, SameActorIdFromTwoHostsIsTwoSendersBothCounted) {
  SenderRegistry r(milliseconds(5000));
  const Clock::time_point t0{};
  const auto a = r.OnStored(0, 111, "host-a", 10, 32, t0);
  EXPECT_TRUE(a.new_sender);
  EXPECT_FALSE(a.has_other);
  const auto b = r.OnStored(0, 222, "host-b", 10, 16, t0 + milliseconds(10));
  EXPECT_TRUE(b.new_sender);
  ASSERT_TRUE(b.has_other);
  EXPECT_EQ(b.other.host, "host-a");
  EXPECT_EQ(b.other.incarnation, 111u);
  EXPECT_FALSE(r.OnStored(0, 111, "host-a", 10, 32, t0 + milliseconds(20)).new_sender);

  EXPECT_EQ(r.Live(t0 + milliseconds(20)), 2u);
  EXPECT_EQ(r.seen(), 2u);
  EXPECT_EQ(r.inserts_by_actor().at(0), 80u);
  EXPECT_EQ(r.senders().at({0, 111}).inserts, 64u);
  EXPECT_EQ(r.senders().at({0, 222}).inserts, 16u);
}

TEST(SenderRegistryTest, AKilledSenderStopsBeingLiveAndIsForgottenButItsInsertsStay) {
  SenderRegistry r(milliseconds(1000), milliseconds(10000));
  const Clock::time_point t0{};
  r.OnStored(1, 5, "h", 100, 10, t0);
  r.OnStored(2, 6, "h", 101, 10, t0);
  EXPECT_EQ(r.Live(t0 + milliseconds(500)), 2u);
  // Actor 1 is killed and restarted: a new incarnation; the old one falls silent.
  const auto restarted = r.OnStored(1, 7, "h", 102, 10, t0 + milliseconds(600));
  EXPECT_TRUE(restarted.new_sender);
  ASSERT_TRUE(restarted.has_other);
  EXPECT_EQ(restarted.other.pid, 100u);
  r.OnStored(2, 6, "h", 101, 10, t0 + milliseconds(1500));
  r.OnStored(1, 7, "h", 102, 10, t0 + milliseconds(1500));
  EXPECT_EQ(r.Live(t0 + milliseconds(1500)), 2u) << "the killed incarnation no longer takes a share";
  EXPECT_EQ(r.seen(), 3u);
  r.Forget(t0 + milliseconds(10001));
  EXPECT_EQ(r.senders().size(), 2u);
  EXPECT_EQ(r.senders().count({1, 5}), 0u);
  EXPECT_EQ(r.inserts_by_actor().at(1), 30u);
}

TEST(SenderRegistryTest, ANewSenderAfterTheOldOneWentSilentHasNoLiveTwin) {
  SenderRegistry r(milliseconds(1000));
  const Clock::time_point t0{};
  r.OnStored(3, 1, "h", 1, 1, t0);
  const auto later = r.OnStored(3, 2, "h", 2, 1, t0 + milliseconds(5000));
  EXPECT_TRUE(later.new_sender);
  EXPECT_FALSE(later.has_other);
}

}  // namespace
}  // namespace dtd3::replay
