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
  float obs[kObsDim];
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

TEST(ObservationTest, NoThreatsGiveSentinelSlotsAndZeroVelocity) {
  config::EnvConfig config = ArenaConfig(0, 0);
  config.set_sentinel(3.5);
  UavEnv env(config);
  float obs[kObsDim];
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
  float obs[kObsDim];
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
  float obs[kObsDim];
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
  float obs[kObsDim];
  env.Reset(11, obs);
  const SensorFrame& f = env.sensor();
  EXPECT_FLOAT_EQ(obs[kObsUavPos], static_cast<float>(f.uav_pos.x / 100.0));
  EXPECT_NE(f.uav_pos.x, env.uav().pos.x);
  // Rebuilding from the same frame gives the same observation.
  ObservationHistory history;
  history.Reset(5);
  float again[kObsDim];
  BuildObservation(config, env.goal(), f, &history, again);
  for (int i = 0; i < kObsNearestVelAcc; ++i) EXPECT_EQ(obs[i], again[i]) << i;
}

}  // namespace
}  // namespace dtd3::env
