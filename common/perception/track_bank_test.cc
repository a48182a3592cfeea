#include "common/perception/track_bank.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/env/rng.h"

namespace dtd3::perception {
namespace {

double Dist(env::Vec2 a, env::Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

// Two threats on crossing paths seen from a UAV at the origin: track 7
// starts near (10 m) and flies out, track 3 starts far (40 m) and flies in,
// so they swap distance order halfway. Each frame lists the reports nearest
// first (as the observation sorts them), with calm noise.
TEST(TrackBankTest, EachFilterFollowsItsOwnTrackIdThroughADistanceSwap) {
  TrackBank bank;
  env::Rng rng(3);
  const auto pos7 = [](int t) { return env::Vec2{10.0 + 0.75 * t, 5.0}; };
  const auto pos3 = [](int t) { return env::Vec2{40.0 - 0.75 * t, 6.0}; };
  bool swapped = false;
  for (int t = 0; t <= 40; ++t) {
    std::vector<env::TrackReport> frame = {{7, pos7(t), false}, {3, pos3(t), false}};
    for (auto& r : frame) r.pos = {r.pos.x + 0.3 * rng.Normal(), r.pos.y + 0.3 * rng.Normal()};
    std::sort(frame.begin(), frame.end(), [](const env::TrackReport& a, const env::TrackReport& b) {
      return std::hypot(a.pos.x, a.pos.y) < std::hypot(b.pos.x, b.pos.y);
    });
    swapped = swapped || frame[0].track_id == 3;
    bank.Step(frame);
    if (t < 3) continue;
    ASSERT_NE(bank.Find(7), nullptr);
    ASSERT_NE(bank.Find(3), nullptr);
    EXPECT_LT(Dist(bank.Find(7)->position(), pos7(t)), 1.0) << "t " << t;
    EXPECT_LT(Dist(bank.Find(3)->position(), pos3(t)), 1.0) << "t " << t;
  }
  EXPECT_TRUE(swapped);
  EXPECT_EQ(bank.size(), 2);
  EXPECT_NEAR(bank.Find(7)->velocity().x, 1.5, 0.3);
  EXPECT_NEAR(bank.Find(3)->velocity().x, -1.5, 0.3);
}

TEST(TrackBankTest, AnUnobservedTrackIsPredictedOnly) {
  TrackBank bank;
  for (int t = 0; t <= 20; ++t) {
    const env::TrackReport r[2] = {{0, {0.5 * t, 0}, false}, {1, {50, 0.5 * t}, false}};
    bank.Step(r, 2);
  }
  const StateEstimate expected = bank.Find(1)->PredictAhead(3);
  for (int t = 21; t <= 23; ++t) {
    const env::TrackReport r = {0, {0.5 * t, 0}, false};
    bank.Step(&r, 1);  // track 1 missing
  }
  EXPECT_EQ(bank.frames_since_report(1), 3);
  EXPECT_EQ(bank.frames_since_report(0), 0);
  EXPECT_LT((bank.Find(1)->estimate().x - expected.x).norm(), 1e-12);
  EXPECT_NEAR(bank.Find(1)->position().y, 11.5, 0.05);  // coasting on at 1 m/s
}

TEST(TrackBankTest, ResetForgetsEveryTrack) {
  TrackBank bank;
  const env::TrackReport r = {2, {1, 1}, false};
  bank.Step(&r, 1);
  ASSERT_NE(bank.Find(2), nullptr);
  bank.Reset();
  EXPECT_EQ(bank.size(), 0);
  EXPECT_EQ(bank.Find(2), nullptr);
  const env::TrackReport far = {2, {80, 80}, false};
  bank.Step(&far, 1);  // a fresh start, not an update from (1, 1)
  EXPECT_EQ(bank.Find(2)->position().x, 80.0);
}

TEST(TrackBankDeathTest, MoreTracksThanCapacityOrADuplicateIdIsACheckFailure) {
  TrackBank bank;
  std::vector<env::TrackReport> many;
  for (int i = 0; i < TrackBank::kCapacity; ++i) many.push_back({i, {1.0 * i, 0}, false});
  bank.Step(many);
  const env::TrackReport extra = {99, {0, 0}, false};
  EXPECT_DEATH(bank.Step(&extra, 1), "more than");
  TrackBank other;
  const env::TrackReport twice[2] = {{4, {0, 0}, false}, {4, {1, 1}, false}};
  EXPECT_DEATH(other.Step(twice, 2), "twice");
}

}  // namespace
}  // namespace dtd3::perception
