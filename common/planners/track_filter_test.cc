#include "common/planners/track_filter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/env/rng.h"

namespace dtd3::planners {
namespace {

TrackFilterParams NoisyParams() {
  TrackFilterParams p;
  p.dt_s = 0.5;
  p.calm_std_m = 0.3;
  p.storm_std_m = 2.0;
  p.p_calm_to_storm = 0.02;
  p.p_storm_to_calm = 0.05;
  p.outlier_prob = 0.03;
  p.outlier_min_m = 5.0;
  p.outlier_max_m = 15.0;
  p.accel_std_mps2 = 0.7;
  p.max_speed_mps = 2.0;
  p.gate_m = 8.0;
  return p;
}

TEST(TrackFilterTest, EstimatesTheVelocityOfAConstantVelocityTarget) {
  TrackFilter f(NoisyParams());
  env::Rng rng(5);
  const env::Vec2 vel{1.5, -0.8};
  env::Vec2 truth{20, 60}, mean_vel;
  for (int t = 0; t < 80; ++t) {
    truth = truth + 0.5 * vel;
    const env::Vec2 report{truth.x + 0.3 * rng.Normal(), truth.y + 0.3 * rng.Normal()};
    f.Update(&report, 1);
    ASSERT_EQ(f.size(), 1);
    if (t >= 40) mean_vel = mean_vel + (1.0 / 40) * f.track(0).vel;
    if (t >= 10) {
      EXPECT_NEAR(f.track(0).pos.x, truth.x, 1.0) << t;
    }
  }
  // Unbiased, and each estimate within the filter's steady-state spread.
  EXPECT_NEAR(mean_vel.x, vel.x, 0.15);
  EXPECT_NEAR(mean_vel.y, vel.y, 0.15);
  EXPECT_NEAR(f.track(0).vel.x, vel.x, 1.0);
  EXPECT_EQ(f.outliers(), 0);
  EXPECT_LT(f.storm_probability(), 0.5);
}

TEST(TrackFilterTest, AnOutlierOnlyLetsTheTrackCoast) {
  TrackFilter f(NoisyParams());
  env::Vec2 truth{50, 50};
  for (int t = 0; t < 20; ++t) {
    truth.x += 0.5;  // 1 m/s
    f.Update(&truth, 1);
  }
  truth.x += 0.5;
  const env::Vec2 outlier{truth.x, truth.y + 12.0};
  f.Update(&outlier, 1);
  EXPECT_EQ(f.outliers(), 1);
  EXPECT_NEAR(f.track(0).pos.y, 50.0, 0.5);
  EXPECT_NEAR(f.track(0).pos.x, truth.x, 0.5);
}

TEST(TrackFilterTest, KeepsIdentitiesWhenTheSlotOrderChanges) {
  TrackFilter f(NoisyParams());
  // Two targets on parallel lanes moving in opposite directions; the
  // reports swap order every tick (as distance-sorted slots do).
  env::Vec2 a{10, 40}, b{90, 44};
  for (int t = 0; t < 40; ++t) {
    a.x += 0.75;
    b.x -= 0.75;
    const env::Vec2 reports[2] = {t % 2 ? a : b, t % 2 ? b : a};
    f.Update(reports, 2);
  }
  ASSERT_EQ(f.size(), 2);
  for (int i = 0; i < 2; ++i) {
    const Track& t = f.track(i);
    const env::Vec2 truth = std::fabs(t.pos.y - a.y) < std::fabs(t.pos.y - b.y) ? a : b;
    EXPECT_NEAR(t.pos.x, truth.x, 0.3) << i;
    EXPECT_NEAR(std::fabs(t.vel.x), 1.5, 0.2) << i;
    EXPECT_GT(t.vel.x * (truth.x == a.x ? 1.0 : -1.0), 0.0) << i;
  }
}

TEST(TrackFilterTest, DetectsAStormFromTheInnovations) {
  TrackFilter f(NoisyParams());
  env::Rng rng(9);
  const env::Vec2 truth[3] = {{20, 20}, {50, 70}, {80, 30}};
  env::Vec2 reports[3];
  for (int t = 0; t < 30; ++t) {
    for (int i = 0; i < 3; ++i) reports[i] = {truth[i].x + 2.0 * rng.Normal(), truth[i].y + 2.0 * rng.Normal()};
    f.Update(reports, 3);
  }
  EXPECT_GT(f.storm_probability(), 0.9);
}

TEST(TrackFilterTest, ResetForgetsTheTracks) {
  TrackFilter f(NoisyParams());
  const env::Vec2 r{1, 2};
  f.Update(&r, 1);
  EXPECT_EQ(f.size(), 1);
  f.Reset();
  EXPECT_EQ(f.size(), 0);
  EXPECT_EQ(f.outliers(), 0);
}

}  // namespace
}  // namespace dtd3::planners
