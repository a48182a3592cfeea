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

// EGOCENTRIC: the 34 values of WITH_HEADING_AND_RADII unchanged, then the
// scene in the body frame. Turning the whole scene about the UAV changes the
// world-frame values but not the body-frame block; nearness is a proximity
// of the obstacle's surface; a track's velocity is the difference of its
// reports over two steps, relative to the UAV's velocity.
TEST(ObservationTest, EgocentricVariantSeesTheSceneFromTheUavsHeading) {
  config::EnvConfig ext_cfg = ArenaConfig(2, 2);
  ext_cfg.set_observation(config::EnvConfig::WITH_HEADING_AND_RADII);
  config::EnvConfig ego_cfg = ext_cfg;
  ego_cfg.set_observation(config::EnvConfig::EGOCENTRIC);
  ASSERT_EQ(ObservationDim(ego_cfg), kObsDimEgocentric);
  const double dt = ego_cfg.dt_s();

  // The UAV at (50, 50) flying 2 m/s along `heading`; everything else placed
  // at fixed body-frame offsets: a static 10 m ahead, one 20 m to the left,
  // a threat 8 m ahead closing at 1 m/s, one 15 m to the right at rest, the
  // goal 40 m ahead.
  auto scene = [&](double heading, int step) {
    const Vec2 c{50.0, 50.0};
    auto world = [&](double fwd, double left) {
      return Vec2{c.x + std::cos(heading) * fwd - std::sin(heading) * left,
                  c.y + std::sin(heading) * fwd + std::cos(heading) * left};
    };
    SensorFrame f;
    f.uav_pos = c;
    f.uav_vel = {2.0 * std::cos(heading), 2.0 * std::sin(heading)};
    f.uav_heading_rad = heading;
    f.static_pos = {world(10.0, 0.0), world(0.0, 20.0)};
    f.static_radius_m = {4.0, 6.0};
    // The UAV stays put in this frame sequence; the tracks move in the world.
    const double t = step * dt;
    f.tracks = {{0, world(8.0 - 1.0 * t, 0.0)}, {1, world(0.0, -15.0)}};
    return f;
  };
  const Vec2 goal_offset{40.0, 0.0};
  for (const double heading : {0.0, 0.7, 2.5, -2.0}) {
    const Vec2 goal{50.0 + std::cos(heading) * goal_offset.x, 50.0 + std::sin(heading) * goal_offset.x};
    ObservationHistory h_ext, h_ego;
    h_ext.Reset(2);
    h_ego.Reset(2);
    float ext[kObsDimWithHeadingAndRadii], ego[kObsDimEgocentric];
    for (int step = 0; step < 3; ++step) {
      BuildObservation(ext_cfg, goal, scene(heading, step), &h_ext, ext);
      BuildObservation(ego_cfg, goal, scene(heading, step), &h_ego, ego);
    }
    for (int i = 0; i < kObsDimWithHeadingAndRadii; ++i) EXPECT_EQ(ego[i], ext[i]) << "index " << i;
    const float inv_vmax = static_cast<float>(1.0 / ego_cfg.v_max_mps());
    auto proximity = [](double gap_m) { return static_cast<float>(std::exp(-gap_m / kEgoProximityScaleM)); };
    EXPECT_NEAR(ego[kObsEgoGoalDir + 0], 1.0f, 1e-6) << heading;
    EXPECT_NEAR(ego[kObsEgoGoalDir + 1], 0.0f, 1e-6) << heading;
    EXPECT_NEAR(ego[kObsEgoVel + 0], 2.0f * inv_vmax, 1e-6) << heading;
    EXPECT_NEAR(ego[kObsEgoVel + 1], 0.0f, 1e-6) << heading;
    // Statics, nearest first: bearing, then the proximity of the surface
    // (centre distance - its radius - the UAV's 0.5 m).
    const float* st = ego + kObsEgoStatic;
    EXPECT_NEAR(st[0], 1.0f, 1e-6) << heading;  // ahead
    EXPECT_NEAR(st[1], 0.0f, 1e-6) << heading;
    EXPECT_NEAR(st[2], proximity(10.0 - 4.0 - 0.5), 1e-6) << heading;
    st += kEgoStaticStride;
    EXPECT_NEAR(st[0], 0.0f, 1e-6) << heading;  // to the left
    EXPECT_NEAR(st[1], 1.0f, 1e-6) << heading;
    EXPECT_NEAR(st[2], proximity(20.0 - 6.0 - 0.5), 1e-6) << heading;
    st += kEgoStaticStride;
    for (int i = 0; i < kEgoStaticStride; ++i) EXPECT_EQ(st[i], 0.0f);  // empty slot: nothing near
    // Threat slots, nearest first: the closing one (now 8 - 2 dt m ahead,
    // moving -1 m/s in the world against the UAV's +2: -3 m/s relative),
    // then the resting one to the right (-2 m/s relative).
    const float* th = ego + kObsEgoDynamic;
    EXPECT_NEAR(th[0], 1.0f, 1e-6) << heading;
    EXPECT_NEAR(th[1], 0.0f, 1e-6) << heading;
    EXPECT_NEAR(th[2], proximity(8.0 - 2.0 * dt - 1.5 - 0.5), 1e-6) << heading;
    EXPECT_NEAR(th[3], -3.0f * inv_vmax, 1e-5) << heading;
    EXPECT_NEAR(th[4], 0.0f, 1e-5) << heading;
    th += kEgoDynamicStride;
    EXPECT_NEAR(th[0], 0.0f, 1e-6) << heading;
    EXPECT_NEAR(th[1], -1.0f, 1e-6) << heading;
    EXPECT_NEAR(th[2], proximity(15.0 - 1.5 - 0.5), 1e-6) << heading;
    EXPECT_NEAR(th[3], -2.0f * inv_vmax, 1e-5) << heading;
    EXPECT_NEAR(th[4], 0.0f, 1e-5) << heading;
    for (int k = 2; k < kDynamicSlots; ++k) {
      for (int i = 0; i < kEgoDynamicStride; ++i) EXPECT_EQ(ego[kObsEgoDynamic + kEgoDynamicStride * k + i], 0.0f);
    }
  }
}

// A track seen once has no velocity yet: 0 in its slot.
TEST(ObservationTest, EgocentricVelocityIsZeroUntilATrackHasTwoReports) {
  config::EnvConfig cfg = ArenaConfig(0, 1);
  cfg.set_observation(config::EnvConfig::EGOCENTRIC);
  SensorFrame f;
  f.uav_pos = {50.0, 50.0};
  f.uav_vel = {1.0, 0.0};
  f.tracks = {{0, {60.0, 50.0}}};
  ObservationHistory h;
  h.Reset(1);
  float obs[kObsDimEgocentric];
  BuildObservation(cfg, {90.0, 50.0}, f, &h, obs);
  EXPECT_GT(obs[kObsEgoDynamic + 2], 0.0f);  // seen...
  EXPECT_EQ(obs[kObsEgoDynamic + 3], 0.0f);  // ...but not yet its velocity
  EXPECT_EQ(obs[kObsEgoDynamic + 4], 0.0f);
  f.tracks[0].pos = {59.0, 50.0};
  BuildObservation(cfg, {90.0, 50.0}, f, &h, obs);
  EXPECT_NEAR(obs[kObsEgoDynamic + 3], (-1.0 / cfg.dt_s() - 1.0) / cfg.v_max_mps(), 1e-5);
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
