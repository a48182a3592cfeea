#include "common/env/uav_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "common/env/env_test_util.h"
#include "common/env/geometry.h"
#include "common/env/rng.h"

namespace dtd3::env {
namespace {

using testing::ArenaConfig;
using testing::MakeThreat;
using testing::PlaceUav;

constexpr Vec2 kFarGoal{95.0, 95.0};

double ExpectedWrap(double a) {
  if (a > kPi) a -= 2.0 * kPi;
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

TEST(UavEnvDynamicsTest, FollowsEquationOneStepByStep) {
  const config::EnvConfig config = ArenaConfig(0, 0);
  UavEnv env(config);
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  PlaceUav(&env, {50.0, 50.0}, 1.0, 0.3, kFarGoal, obs);

  // Speed up into v_max, turn left across +pi, slow down into v_min.
  const float actions[][2] = {{0.5f, -0.2f}, {1, 1},      {1, 1},     {1, 1},      {1, 1},   {1, 1},
                              {1, 1},        {1, 1},      {-1, 0},    {-1, 0.3f},  {-1, -1}, {-1, -1},
                              {-1, -1},      {0.25f, -1}, {-1, 0.5f}, {-1, -0.5f}, {-1, 1}};
  double x = 50.0, y = 50.0, v = 1.0, psi = 0.3;
  const double dt = config.dt_s();
  bool hit_vmax = false, hit_vmin = false, wrapped = false;
  for (const auto& a : actions) {
    const StepResult r = env.Step(a, obs);
    ASSERT_FALSE(r.terminated || r.truncated);
    x = x + v * std::cos(psi) * dt;
    y = y + v * std::sin(psi) * dt;
    const double v_raw = v + a[0] * config.u_max_mps2() * dt;
    v = std::min(std::max(v_raw, config.v_min_mps()), config.v_max_mps());
    hit_vmax = hit_vmax || v_raw > config.v_max_mps();
    hit_vmin = hit_vmin || v_raw < config.v_min_mps();
    const double psi_raw = psi + a[1] * config.w_max_radps() * dt;
    psi = ExpectedWrap(psi_raw);
    wrapped = wrapped || psi_raw > kPi;
    EXPECT_DOUBLE_EQ(env.uav().pos.x, x);
    EXPECT_DOUBLE_EQ(env.uav().pos.y, y);
    EXPECT_DOUBLE_EQ(env.uav().speed_mps, v);
    EXPECT_DOUBLE_EQ(env.uav().heading_rad, psi);
    EXPECT_GT(env.uav().heading_rad, -kPi);
    EXPECT_LE(env.uav().heading_rad, kPi);
  }
  EXPECT_TRUE(hit_vmax);
  EXPECT_TRUE(hit_vmin);
  EXPECT_TRUE(wrapped);
  EXPECT_EQ(env.uav().speed_mps, config.v_min_mps());
}

TEST(UavEnvDynamicsTest, ClipsOutOfRangeActionsAndTreatsNanAsZero) {
  const config::EnvConfig config = ArenaConfig(0, 0);
  auto run = [&](float a0, float a1) {
    UavEnv env(config);
    float obs[kMaxObsDim];
    env.Reset(3, obs);
    PlaceUav(&env, {50.0, 50.0}, 1.0, 0.0, kFarGoal, obs);
    const float action[2] = {a0, a1};
    env.Step(action, obs);
    env.Step(action, obs);
    return std::make_pair(env.uav(), env.metrics().energy);
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto [ref_max, e_max] = run(1.0f, -1.0f);
  const auto [big, e_big] = run(5.0f, -7.0f);
  EXPECT_EQ(big.speed_mps, ref_max.speed_mps);
  EXPECT_EQ(big.heading_rad, ref_max.heading_rad);
  EXPECT_EQ(big.pos.x, ref_max.pos.x);
  EXPECT_EQ(e_big, e_max);  // energy counts the clipped action
  EXPECT_DOUBLE_EQ(e_max, 2 * 2.0 * config.dt_s());

  const auto [ref_zero, e_zero] = run(0.0f, 0.0f);
  const auto [with_nan, e_nan] = run(nan, nan);
  EXPECT_EQ(with_nan.speed_mps, ref_zero.speed_mps);
  EXPECT_EQ(with_nan.heading_rad, ref_zero.heading_rad);
  EXPECT_EQ(with_nan.pos.x, ref_zero.pos.x);
  EXPECT_EQ(e_nan, 0.0);
  EXPECT_EQ(with_nan.speed_mps, 1.0);
}

TEST(UavEnvResetTest, LayoutHonoursTheSpawnRules) {
  const config::EnvConfig config;  // s3d5 defaults
  UavEnv env(config);
  float obs[kMaxObsDim];
  const double arena = config.arena_size_m(), margin = config.spawn_margin_m();
  for (uint64_t seed = 0; seed < 300; ++seed) {
    env.Reset(seed, obs);
    const Vec2 s = env.uav().pos, g = env.goal();
    for (Vec2 p : {s, g}) {
      EXPECT_GE(p.x, margin);
      EXPECT_LE(p.x, arena - margin);
      EXPECT_GE(p.y, margin);
      EXPECT_LE(p.y, arena - margin);
    }
    EXPECT_GE(Distance(s, g), config.min_start_goal_distance_m());
    EXPECT_EQ(env.uav().speed_mps, 0.0);
    const double to_goal = std::atan2(g.y - s.y, g.x - s.x);
    EXPECT_LE(std::fabs(WrapAngle(env.uav().heading_rad - to_goal)), kHeadingJitterRad + 1e-12);

    const auto& statics = env.static_obstacles();
    ASSERT_EQ(statics.size(), 3u);
    for (size_t i = 0; i < statics.size(); ++i) {
      const StaticObstacle& o = statics[i];
      EXPECT_GE(o.radius_m, config.static_radius_min_m());
      EXPECT_LE(o.radius_m, config.static_radius_max_m());
      EXPECT_GE(Distance(o.pos, s) - o.radius_m - config.uav_radius_m(), config.static_clearance_m());
      EXPECT_GE(Distance(o.pos, g) - o.radius_m - config.uav_radius_m(), config.static_clearance_m());
      for (size_t j = 0; j < i; ++j) {
        EXPECT_GE(Distance(o.pos, statics[j].pos), o.radius_m + statics[j].radius_m);
      }
    }
    const auto& threats = env.threats();
    ASSERT_EQ(threats.size(), 5u);
    for (size_t i = 0; i < threats.size(); ++i) {
      const Threat& t = threats[i];
      EXPECT_EQ(t.track_id, static_cast<int>(i));
      EXPECT_EQ(t.radius_m, config.threat().radius_m());
      EXPECT_GE(Distance(t.pos, s), config.threat().spawn_min_distance_m());
      for (const StaticObstacle& o : statics) {
        EXPECT_GE(Distance(t.pos, o.pos), o.radius_m + t.radius_m);
      }
    }
    EXPECT_FALSE(env.done());
    EXPECT_EQ(env.step_count(), 0);
  }
}

TEST(UavEnvTerminationTest, ReachingTheGoalTerminates) {
  UavEnv env(ArenaConfig(0, 0));
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  // One step of 1 m leaves exactly goal_radius (2.5 m): <= counts.
  PlaceUav(&env, {50.0, 50.0}, 2.0, 0.0, {53.5, 50.0}, obs);
  const float a[2] = {0, 0};
  const StepResult r = env.Step(a, obs);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(r.outcome, Outcome::kGoal);
  EXPECT_NEAR(r.reward, 200.0 + 1.0 - 0.05, 1e-4);
  EXPECT_EQ(r.cost, 0.0f);
  EXPECT_TRUE(env.done());
  EXPECT_EQ(env.metrics().outcome, Outcome::kGoal);
}

TEST(UavEnvTerminationTest, HittingAStaticObstacleTerminates) {
  UavEnv env(ArenaConfig(0, 0));
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  env.mutable_static_obstacles().push_back({{55.0, 50.0}, 4.0});
  PlaceUav(&env, {50.0, 50.0}, 2.0, 0.0, kFarGoal, obs);  // gap 0.5 before
  const float a[2] = {0, 0};
  const StepResult r = env.Step(a, obs);  // centre distance 4.0 < 4.5
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(r.outcome, Outcome::kCollision);
  EXPECT_EQ(r.cost, 1.0f);
  EXPECT_LT(r.reward, -200.0f);
}

TEST(UavEnvTerminationTest, NearMissIsNotACollision) {
  UavEnv env(ArenaConfig(0, 0));
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  env.mutable_static_obstacles().push_back({{55.0, 50.0}, 4.0});
  PlaceUav(&env, {50.0, 50.0}, 1.0, 0.0, kFarGoal, obs);
  const float a[2] = {-1, 0};
  const StepResult r = env.Step(a, obs);  // centre distance exactly 4.5
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.outcome, Outcome::kRunning);
  EXPECT_EQ(r.cost, 1.0f);  // gap 0 < safety margin
}

TEST(UavEnvTerminationTest, HittingAThreatTerminates) {
  UavEnv env(ArenaConfig(0, 1));
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  env.mutable_threats()[0] = MakeThreat(0, {52.5, 50.0}, Intent::kPursuit);
  PlaceUav(&env, {50.0, 50.0}, 1.0, 0.0, kFarGoal, obs);
  const float a[2] = {0, 0};
  const StepResult r = env.Step(a, obs);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.outcome, Outcome::kCollision);
  EXPECT_LT(Distance(env.uav().pos, env.threats()[0].pos), 2.0);
}

TEST(UavEnvTerminationTest, LeavingTheArenaTerminates) {
  UavEnv env(ArenaConfig(0, 0));
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  PlaceUav(&env, {0.4, 50.0}, 1.0, kPi, kFarGoal, obs);
  const float a[2] = {0, 0};
  const StepResult r = env.Step(a, obs);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(r.outcome, Outcome::kOutOfBounds);
  EXPECT_LT(r.reward, -200.0f);
}

TEST(UavEnvTerminationTest, PrecedenceIsCollisionThenOutOfBoundsThenGoal) {
  const float a[2] = {0, 0};
  float obs[kMaxObsDim];
  {
    UavEnv env(ArenaConfig(0, 0));
    env.Reset(1, obs);
    env.mutable_static_obstacles().push_back({{-3.0, 50.0}, 4.0});
    PlaceUav(&env, {0.5, 50.0}, 2.0, kPi, {-0.5, 50.0}, obs);
    EXPECT_EQ(env.Step(a, obs).outcome, Outcome::kCollision);
  }
  {
    UavEnv env(ArenaConfig(0, 0));
    env.Reset(1, obs);
    PlaceUav(&env, {0.5, 50.0}, 2.0, kPi, {-0.5, 50.0}, obs);
    EXPECT_EQ(env.Step(a, obs).outcome, Outcome::kOutOfBounds);
  }
}

TEST(UavEnvTerminationTest, TruncatesAtMaxSteps) {
  config::EnvConfig config = ArenaConfig(0, 0);
  config.set_max_steps(5);
  UavEnv env(config);
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  PlaceUav(&env, {50.0, 50.0}, 0.0, 0.0, kFarGoal, obs);
  const float a[2] = {0, 0};
  for (int i = 1; i < 5; ++i) {
    const StepResult r = env.Step(a, obs);
    EXPECT_FALSE(r.terminated || r.truncated) << i;
    EXPECT_EQ(r.outcome, Outcome::kRunning);
  }
  const StepResult r = env.Step(a, obs);
  EXPECT_FALSE(r.terminated);
  EXPECT_TRUE(r.truncated);
  EXPECT_EQ(r.outcome, Outcome::kTimeout);
  EXPECT_TRUE(env.done());
  EXPECT_EQ(env.metrics().outcome, Outcome::kTimeout);
  EXPECT_EQ(env.metrics().steps, 5);
}

TEST(UavEnvDeathTest, StepAfterTheEndIsACheckFailure) {
  config::EnvConfig config = ArenaConfig(0, 0);
  config.set_max_steps(1);
  UavEnv env(config);
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  const float a[2] = {0, 0};
  env.Step(a, obs);
  EXPECT_DEATH(env.Step(a, obs), "finished episode");
}

TEST(UavEnvRewardTest, EdgeBandAndRiskPenalties) {
  float obs[kMaxObsDim];
  const float a[2] = {0, 0};
  {
    UavEnv env(ArenaConfig(0, 0));
    env.Reset(1, obs);
    PlaceUav(&env, {3.0, 50.0}, 0.0, 0.0, {80.0, 50.0}, obs);
    const StepResult r = env.Step(a, obs);
    // 2 m into the 5 m band: -0.4; step cost -0.05; no shaping (hovering).
    EXPECT_NEAR(r.reward, -0.45, 1e-6);
    EXPECT_EQ(r.cost, 0.0f);
  }
  {
    UavEnv env(ArenaConfig(0, 0));
    env.Reset(1, obs);
    env.mutable_static_obstacles().push_back({{50.0, 58.0}, 4.0});  // gap 3.5
    PlaceUav(&env, {50.0, 50.0}, 0.0, 0.0, {80.0, 50.0}, obs);
    const StepResult r = env.Step(a, obs);
    EXPECT_NEAR(r.reward, -0.05 - (1.0 - 3.5 / 5.0), 1e-6);
    EXPECT_EQ(r.cost, 0.0f);  // 3.5 >= 3 m safety margin
  }
  {
    UavEnv env(ArenaConfig(0, 0));
    env.Reset(1, obs);
    env.mutable_static_obstacles().push_back({{50.0, 56.5}, 4.0});  // gap 2
    PlaceUav(&env, {50.0, 50.0}, 0.0, 0.0, {80.0, 50.0}, obs);
    const StepResult r = env.Step(a, obs);
    EXPECT_NEAR(r.reward, -0.05 - (1.0 - 2.0 / 5.0), 1e-6);
    EXPECT_EQ(r.cost, 1.0f);
  }
}

// Straight flight at v_max to a goal 30 m ahead: 1.5 m per step, the goal
// radius (2.5 m) is reached after 19 steps (1.5 m short of the goal).
TEST(UavEnvMetricsTest, HandScriptedEpisode) {
  config::EnvConfig config = ArenaConfig(0, 0);
  config.mutable_sensor()->set_noise(config::SensorConfig::ON);  // must not matter
  UavEnv env(config);
  float obs[kMaxObsDim];
  env.Reset(9, obs);
  PlaceUav(&env, {20.0, 50.0}, 3.0, 0.0, {50.0, 50.0}, obs);
  const float a[2] = {1, 0};
  double ret = 0.0;
  StepResult r;
  while (!env.done()) {
    r = env.Step(a, obs);
    ret += r.reward;
  }
  const EpisodeMetrics& m = env.metrics();
  EXPECT_EQ(r.outcome, Outcome::kGoal);
  EXPECT_EQ(m.outcome, Outcome::kGoal);
  EXPECT_EQ(m.steps, 19);
  EXPECT_DOUBLE_EQ(m.flight_time_s, 9.5);
  EXPECT_DOUBLE_EQ(m.trajectory_m, 28.5);
  EXPECT_DOUBLE_EQ(m.energy, 19 * 1.0 * 0.5);
  EXPECT_EQ(m.episode_cost, 0.0);
  EXPECT_NEAR(m.episode_return, 19 * (1.5 - 0.05) + 200.0, 1e-9);
  EXPECT_NEAR(ret, m.episode_return, 1e-3);
  EXPECT_EQ(m.min_gap_m, std::numeric_limits<double>::infinity());
}

TEST(UavEnvMetricsTest, CostAndMinGapAlongAnObstacle) {
  config::EnvConfig config = ArenaConfig(0, 0);
  config.mutable_reward()->set_risk_penalty(0.0);
  UavEnv env(config);
  float obs[kMaxObsDim];
  env.Reset(9, obs);
  env.mutable_static_obstacles().push_back({{35.0, 56.0}, 4.0});
  PlaceUav(&env, {20.0, 50.0}, 3.0, 0.0, {50.0, 50.0}, obs);
  const float a[2] = {1, 0};
  while (!env.done()) env.Step(a, obs);
  const EpisodeMetrics& m = env.metrics();
  // Gap < 3 m while |x - 35| < 4.5: x = 32, 33.5, 35, 36.5, 38.
  EXPECT_EQ(m.episode_cost, 5.0);
  EXPECT_DOUBLE_EQ(m.min_gap_m, 1.5);  // abeam at x = 35
  EXPECT_NEAR(m.episode_return, 19 * (1.5 - 0.05) + 200.0, 1e-9);
  EXPECT_EQ(m.steps, 19);
}

// Runs one episode with seeded random actions; returns the concatenated
// observations, rewards and costs (as floats) and the metrics.
std::vector<float> RunEpisode(const config::EnvConfig& config, uint64_t seed) {
  UavEnv env(config);
  Rng actions(777);
  float obs[kMaxObsDim];
  std::vector<float> trace;
  env.Reset(seed, obs);
  trace.insert(trace.end(), obs, obs + kObsDim);
  while (!env.done()) {
    const float a[2] = {static_cast<float>(actions.Uniform(-0.3, 1.0)), static_cast<float>(actions.Uniform(-1.0, 1.0))};
    const StepResult r = env.Step(a, obs);
    trace.insert(trace.end(), obs, obs + kObsDim);
    trace.push_back(r.reward);
    trace.push_back(r.cost);
    trace.push_back(static_cast<float>(r.outcome));
  }
  trace.push_back(static_cast<float>(env.metrics().episode_return));
  return trace;
}

TEST(UavEnvDeterminismTest, SameSeedSameEpisodeBitForBit) {
  const config::EnvConfig config;  // noise on, 3 static, 5 dynamic
  const std::vector<float> a = RunEpisode(config, 42);
  const std::vector<float> b = RunEpisode(config, 42);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
  EXPECT_GT(a.size(), 10u * kObsDim);
  const std::vector<float> c = RunEpisode(config, 43);
  EXPECT_FALSE(a.size() == c.size() && std::memcmp(a.data(), c.data(), a.size() * sizeof(float)) == 0);
  // The first observations differ too (different layouts).
  EXPECT_NE(std::memcmp(a.data(), c.data(), kObsDim * sizeof(float)), 0);
}

TEST(UavEnvDeterminismTest, ResetForgetsThePreviousEpisode) {
  const config::EnvConfig config;
  UavEnv env(config);
  float first[kMaxObsDim], again[kMaxObsDim], obs[kMaxObsDim];
  env.Reset(5, first);
  const float a[2] = {1, 0.5f};
  for (int i = 0; i < 20 && !env.done(); ++i) env.Step(a, obs);
  env.Reset(5, again);
  EXPECT_EQ(std::memcmp(first, again, sizeof(float) * ObservationDim(config)), 0);
  EXPECT_EQ(env.step_count(), 0);
  EXPECT_EQ(env.metrics().trajectory_m, 0.0);
}

}  // namespace
}  // namespace dtd3::env
