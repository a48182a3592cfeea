#include <gtest/gtest.h>

#include <cmath>

#include "common/env/env_test_util.h"
#include "common/env/uav_env.h"

namespace dtd3::env {
namespace {

using testing::ArenaConfig;
using testing::MakeThreat;
using testing::PlaceUav;

TEST(ObservationTest, LayoutNormalisationOrderingAndSentinels) {
  UavEnv env(ArenaConfig(1, 2));
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  env.mutable_static_obstacles()[0] = {{35.0, 40.0}, 4.0};
  env.mutable_threats()[0] = MakeThreat(0, {30.0, 60.0}, Intent::kPursuit);  // 20 m
  env.mutable_threats()[1] = MakeThreat(1, {40.0, 40.0}, Intent::kPursuit);  // 10 m
  PlaceUav(&env, {30.0, 40.0}, 2.0, M_PI / 2, {70.0, 40.0}, obs);

  const float expected[kObsDim] = {
      0.30f, 0.40f,                                                         // UAV position / 100
      0.0f,  2.0f / 3.0f,                                                   // velocity (0, 2) / v_max
      0.70f, 0.40f,                                                         // goal / 100
      0.40f,                                                                // goal distance / 100
      1.0f,  0.0f,                                                          // unit direction to the goal
      0.05f, 0.0f,        2.0f, 2.0f,  2.0f, 2.0f,                          // one static, two sentinels
      0.10f, 0.0f,        0.0f, 0.20f,                                      // threats, nearest first
      2.0f,  2.0f,        2.0f, 2.0f,  2.0f, 2.0f, 0.0f, 0.0f, 0.0f, 0.0f,  // one report so far: no vel/acc
  };
  for (int i = 0; i < kObsDim; ++i) EXPECT_NEAR(obs[i], expected[i], 1e-6) << "index " << i;
}

// WITH_HEADING_AND_RADII: the paper's 29 values unchanged, then the heading
// (visible even at rest, where the velocity is (0, 0)) and the static radii.
TEST(ObservationTest, HeadingAndRadiiVariantAppendsToThePaperLayout) {
  config::EnvConfig paper_cfg = ArenaConfig(2, 1);
  config::EnvConfig ext_cfg = paper_cfg;
  ext_cfg.set_observation(config::EnvConfig::WITH_HEADING_AND_RADII);
  ASSERT_EQ(ObservationDim(paper_cfg), kObsDim);
  ASSERT_EQ(ObservationDim(ext_cfg), kObsDimWithHeadingAndRadii);
  UavEnv paper(paper_cfg), ext(ext_cfg);
  float a[kObsDim], b[kObsDimWithHeadingAndRadii];
  paper.Reset(5, a);
  ext.Reset(5, b);
  for (UavEnv* e : {&paper, &ext}) {
    e->mutable_static_obstacles()[0] = {{30.0, 48.0}, 4.0};  // 8 m from the UAV: nearest
    e->mutable_static_obstacles()[1] = {{30.0, 20.0}, 7.5};  // 20 m
    e->mutable_threats()[0] = MakeThreat(0, {60.0, 60.0}, Intent::kPursuit);
  }
  PlaceUav(&paper, {30.0, 40.0}, 0.0, 2.0, {70.0, 40.0}, a);
  PlaceUav(&ext, {30.0, 40.0}, 0.0, 2.0, {70.0, 40.0}, b);
  for (int i = 0; i < kObsDim; ++i) EXPECT_EQ(a[i], b[i]) << "index " << i;
  EXPECT_EQ(b[kObsUavVel], 0.0f);                        // at rest the paper's layout hides the heading...
  EXPECT_NEAR(b[kObsHeading + 0], std::cos(2.0), 1e-6);  // ...this one shows it
  EXPECT_NEAR(b[kObsHeading + 1], std::sin(2.0), 1e-6);
  EXPECT_NEAR(b[kObsStaticRadius + 0], 0.04f, 1e-6);  // nearest first, / arena
  EXPECT_NEAR(b[kObsStaticRadius + 1], 0.075f, 1e-6);
  EXPECT_EQ(b[kObsStaticRadius + 2], 0.0f);  // empty slot
}

// The curriculum hook: presence 0 places no threat, 1 places them all and
// leaves the episode bit-identical to one without the hook.
TEST(ObservationTest, ThreatPresenceControlsHowManyThreatsAnEpisodeHas) {
  const config::EnvConfig cfg = ArenaConfig(1, 3);
  UavEnv plain(cfg), none(cfg), all(cfg);
  float a[kMaxObsDim], b[kMaxObsDim], c[kMaxObsDim];
  none.set_threat_presence(0.0);
  all.set_threat_presence(1.0);
  plain.Reset(9, a);
  none.Reset(9, b);
  all.Reset(9, c);
  EXPECT_EQ(none.threats().size(), 0u);
  EXPECT_EQ(b[kObsDynamic], cfg.sentinel());
  ASSERT_EQ(all.threats().size(), 3u);
  for (int i = 0; i < kObsDim; ++i) EXPECT_EQ(a[i], c[i]) << i;
}

TEST(ObservationTest, NoThreatsGiveSentinelSlotsAndZeroVelocity) {
  config::EnvConfig config = ArenaConfig(0, 0);
  config.set_sentinel(3.5);
  UavEnv env(config);
  float obs[kMaxObsDim];
  env.Reset(2, obs);
  for (int i = kObsStatic; i < kObsNearestVelAcc; ++i) EXPECT_EQ(obs[i], 3.5f) << i;
  for (int i = kObsNearestVelAcc; i < kObsDim; ++i) EXPECT_EQ(obs[i], 0.0f) << i;
}

TEST(ObservationTest, KeepsTheFiveNearestOfMoreTracks) {
  const config::EnvConfig config;
  SensorFrame frame;
  frame.uav_pos = {50.0, 50.0};
  const double dists[] = {30.0, 5.0, 25.0, 12.0, 40.0, 7.0, 18.0};
  for (int i = 0; i < 7; ++i) frame.tracks.push_back({i, {50.0 + dists[i], 50.0}, false});
  float obs[kMaxObsDim];
  BuildObservation(config, {90.0, 90.0}, frame, nullptr, obs);
  const double nearest[] = {5.0, 7.0, 12.0, 18.0, 25.0};
  for (int k = 0; k < kDynamicSlots; ++k) {
    EXPECT_NEAR(obs[kObsDynamic + 2 * k], nearest[k] / 100.0, 1e-7) << k;
    EXPECT_EQ(obs[kObsDynamic + 2 * k + 1], 0.0f);
  }
  for (int i = kObsNearestVelAcc; i < kObsDim; ++i) EXPECT_EQ(obs[i], 0.0f);  // no history
}

TEST(ObservationTest, NearestTrackVelocityAndAccelerationByFiniteDifferences) {
  const config::EnvConfig config;  // dt 0.5, v_max 3, u_max 1
  ObservationHistory history;
  history.Reset(2);
  SensorFrame frame;
  frame.uav_pos = {50.0, 50.0};
  frame.tracks = {{0, {60.0, 50.0}, false}, {1, {10.0, 10.0}, false}};
  float obs[kMaxObsDim];
  BuildObservation(config, {90.0, 90.0}, frame, &history, obs);
  for (int i = kObsNearestVelAcc; i < kObsDim; ++i) EXPECT_EQ(obs[i], 0.0f);

  frame.tracks[0].pos = {61.0, 50.5};
  BuildObservation(config, {90.0, 90.0}, frame, &history, obs);
  EXPECT_NEAR(obs[kObsNearestVelAcc + 0], 2.0 / 3.0, 1e-6);  // (1 m / 0.5 s) / 3
  EXPECT_NEAR(obs[kObsNearestVelAcc + 1], 1.0 / 3.0, 1e-6);
  EXPECT_EQ(obs[kObsNearestVelAcc + 2], 0.0f);  // two reports only
  EXPECT_EQ(obs[kObsNearestVelAcc + 3], 0.0f);

  frame.tracks[0].pos = {63.0, 51.5};
  BuildObservation(config, {90.0, 90.0}, frame, &history, obs);
  EXPECT_NEAR(obs[kObsNearestVelAcc + 0], 4.0 / 3.0, 1e-6);
  EXPECT_NEAR(obs[kObsNearestVelAcc + 1], 2.0 / 3.0, 1e-6);
  EXPECT_NEAR(obs[kObsNearestVelAcc + 2], 4.0, 1e-5);  // (63 - 122 + 60) / 0.25
  EXPECT_NEAR(obs[kObsNearestVelAcc + 3], 2.0, 1e-5);

  // Track 1 becomes the nearest: its own (static) history is used.
  frame.uav_pos = {12.0, 10.0};
  BuildObservation(config, {90.0, 90.0}, frame, &history, obs);
  EXPECT_NEAR(obs[kObsDynamic + 0], -2.0 / 100.0, 1e-7);
  for (int i = kObsNearestVelAcc; i < kObsDim; ++i) EXPECT_NEAR(obs[i], 0.0f, 1e-9) << i;
}

TEST(ObservationTest, UsesTheSensorFrameNotGroundTruth) {
  const config::EnvConfig config;  // noise on
  UavEnv env(config);
  float obs[kMaxObsDim];
  env.Reset(11, obs);
  const SensorFrame& f = env.sensor();
  EXPECT_FLOAT_EQ(obs[kObsUavPos], static_cast<float>(f.uav_pos.x / 100.0));
  EXPECT_NE(f.uav_pos.x, env.uav().pos.x);
  // Rebuilding from the same frame gives the same observation.
  ObservationHistory history;
  history.Reset(5);
  float again[kMaxObsDim];
  BuildObservation(config, env.goal(), f, &history, again);
  for (int i = 0; i < kObsNearestVelAcc; ++i) EXPECT_EQ(obs[i], again[i]) << i;
}

}  // namespace
}  // namespace dtd3::env
