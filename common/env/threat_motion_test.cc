#include "common/env/threat_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/env/env_test_util.h"
#include "common/env/geometry.h"
#include "common/env/uav_env.h"

namespace dtd3::env {
namespace {

using testing::ArenaConfig;
using testing::MakeThreat;
using testing::PlaceUav;

// A UAV parked in the corner (0, 0) cannot be hit: a threat's centre stays
// >= 1.5 m from both walls, i.e. >= 2.12 m > 2 m collision distance away.
constexpr Vec2 kCorner{0.0, 0.0};
constexpr float kHover[2] = {0, 0};

config::EnvConfig OneThreatConfig() {
  config::EnvConfig c = ArenaConfig(0, 1);
  c.set_max_steps(100000);
  return c;
}

double Cosine(Vec2 a, Vec2 b) { return Dot(a, b) / (Length(a) * Length(b)); }

void ExpectWithinLimits(const config::EnvConfig& c, const Threat& t) {
  EXPECT_LE(Length(t.vel), c.threat().max_speed_mps() + 1e-9);
  EXPECT_LE(Length(t.acc), c.threat().max_accel_mps2() + 1e-9);
  EXPECT_GE(t.pos.x, t.radius_m);
  EXPECT_LE(t.pos.x, c.arena_size_m() - t.radius_m);
  EXPECT_GE(t.pos.y, t.radius_m);
  EXPECT_LE(t.pos.y, c.arena_size_m() - t.radius_m);
}

TEST(ThreatMotionTest, PursuitClosesOnAHoveringUav) {
  const config::EnvConfig c = OneThreatConfig();
  UavEnv env(c);
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  env.mutable_threats()[0] = MakeThreat(0, {40.0, 35.0}, Intent::kPursuit);
  PlaceUav(&env, {20.0, 20.0}, 0.0, 0.0, {90.0, 90.0}, obs);
  double prev = Distance(env.threats()[0].pos, env.uav().pos);
  const double start = prev;
  for (int i = 0; i < 10; ++i) {
    env.Step(kHover, obs);
    const double d = Distance(env.threats()[0].pos, env.uav().pos);
    EXPECT_LT(d, prev) << "step " << i;
    prev = d;
    ExpectWithinLimits(c, env.threats()[0]);
  }
  // Speeds 0.5, 1, 1.5, then 2 m/s (semi-implicit Euler, dt 0.5): 10 steps
  // cover 0.25 + 0.5 + 0.75 + 7 x 1 = 8.5 m straight at the UAV.
  EXPECT_NEAR(start - prev, 8.5, 1e-9);
}

// The UAV flies east at 3 m/s along y = 50; the threat starts 20 m south of
// the UAV's path at x = 50. Interception point: (50, 50) at t = 10 s.
struct CrossingRun {
  Vec2 first_vel;
  double min_dist = 1e9;
  Outcome outcome = Outcome::kRunning;
};
CrossingRun RunCrossing(const config::EnvConfig& c, Intent intent) {
  UavEnv env(c);
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  env.mutable_threats()[0] = MakeThreat(0, {50.0, 30.0}, intent);
  PlaceUav(&env, {20.0, 50.0}, 3.0, 0.0, {95.0, 95.0}, obs);
  CrossingRun run;
  for (int i = 0; i < 40 && !env.done(); ++i) {
    run.outcome = env.Step(kHover, obs).outcome;
    if (i == 0) run.first_vel = env.threats()[0].vel;
    run.min_dist = std::min(run.min_dist, Distance(env.threats()[0].pos, env.uav().pos));
  }
  return run;
}

TEST(ThreatMotionTest, InterceptLeadsTheMovingUav) {
  const config::EnvConfig c = OneThreatConfig();
  const CrossingRun intercept = RunCrossing(c, Intent::kIntercept);
  const Vec2 from{50.0, 30.0};
  // Heads for the interception point, not for the UAV's current position.
  EXPECT_GT(Cosine(intercept.first_vel, Vec2{50.0, 50.0} - from), 0.999);
  EXPECT_LT(Cosine(intercept.first_vel, Vec2{20.0, 50.0} - from), 0.6);
  EXPECT_EQ(intercept.outcome, Outcome::kCollision);

  // Pure pursuit of the faster UAV falls behind it.
  const CrossingRun pursuit = RunCrossing(c, Intent::kPursuit);
  EXPECT_NE(pursuit.outcome, Outcome::kCollision);
  EXPECT_GT(pursuit.min_dist, intercept.min_dist + 2.0);
}

TEST(ThreatMotionTest, InterceptWithoutLeadIsPursuit) {
  config::EnvConfig c = OneThreatConfig();
  c.mutable_threat()->set_intercept_max_lead_s(0.0);
  const CrossingRun intercept = RunCrossing(c, Intent::kIntercept);
  const CrossingRun pursuit = RunCrossing(c, Intent::kPursuit);
  EXPECT_EQ(intercept.min_dist, pursuit.min_dist);
  EXPECT_EQ(intercept.first_vel.x, pursuit.first_vel.x);
}

TEST(ThreatMotionTest, AmbushLoitersAtTheGoalThenDashes) {
  const config::EnvConfig c = OneThreatConfig();
  const double loiter = c.threat().ambush_loiter_radius_m();
  UavEnv env(c);
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  const Vec2 goal{80.0, 80.0};
  Threat t = MakeThreat(0, {83.0, 80.0}, Intent::kAmbush);
  t.waypoint = goal;
  env.mutable_threats()[0] = t;
  PlaceUav(&env, {20.0, 20.0}, 0.0, 0.0, goal, obs);
  double travelled = 0.0;
  for (int i = 0; i < 400; ++i) {
    const Vec2 before = env.threats()[0].pos;
    env.Step(kHover, obs);
    const Threat& now = env.threats()[0];
    travelled += Distance(before, now.pos);
    ASSERT_LE(Distance(now.pos, goal), loiter) << "step " << i;
    EXPECT_FALSE(now.triggered);
    EXPECT_LE(Length(now.vel), kLoiterSpeedFraction * c.threat().max_speed_mps() + 1e-9);
    ExpectWithinLimits(c, now);
  }
  EXPECT_GT(travelled, 50.0);  // it loiters, it does not park

  // The UAV comes within the trigger distance: the threat dashes at it.
  env.mutable_uav().pos = {80.0, 68.0};  // 12 m from the goal: 4..20 m away
  env.RefreshObservation(obs);
  ASSERT_LE(Distance(env.threats()[0].pos, env.uav().pos), c.threat().ambush_trigger_m());
  int steps = 0;
  double prev = Distance(env.threats()[0].pos, env.uav().pos);
  Outcome outcome = Outcome::kRunning;
  while (!env.done() && steps < 40) {
    outcome = env.Step(kHover, obs).outcome;
    ++steps;
    EXPECT_TRUE(env.threats()[0].triggered);
    const double d = Distance(env.threats()[0].pos, env.uav().pos);
    if (steps > 4) {
      EXPECT_LT(d, prev) << steps;  // after turning round
    }
    prev = d;
  }
  EXPECT_EQ(outcome, Outcome::kCollision);
  EXPECT_LT(steps, 25);
}

TEST(ThreatMotionTest, AmbushTravelsToTheGoalFirst) {
  const config::EnvConfig c = OneThreatConfig();
  UavEnv env(c);
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  const Vec2 goal{80.0, 80.0};
  Threat t = MakeThreat(0, {20.0, 80.0}, Intent::kAmbush);
  t.waypoint = goal;
  env.mutable_threats()[0] = t;
  PlaceUav(&env, kCorner, 0.0, 0.0, goal, obs);
  for (int i = 0; i < 80; ++i) env.Step(kHover, obs);  // 60 m at 2 m/s: 30 s
  EXPECT_LE(Distance(env.threats()[0].pos, goal), c.threat().ambush_loiter_radius_m());
}

TEST(ThreatMotionTest, PatrolTurnsSuddenlyAndKeepsMoving) {
  const config::EnvConfig c = OneThreatConfig();
  UavEnv env(c);
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  Threat t = MakeThreat(0, {50.0, 50.0}, Intent::kPatrol);
  t.waypoint = {80.0, 50.0};
  env.mutable_threats()[0] = t;
  PlaceUav(&env, kCorner, 0.0, 0.0, {90.0, 90.0}, obs);
  std::vector<double> heading;
  int waypoint_changes = 0, moving = 0;
  const int steps = 800;
  for (int i = 0; i < steps; ++i) {
    const Vec2 wp = env.threats()[0].waypoint;
    env.Step(kHover, obs);
    const Threat& now = env.threats()[0];
    waypoint_changes += now.waypoint.x != wp.x || now.waypoint.y != wp.y;
    moving += Length(now.vel) > 0.5 * c.threat().max_speed_mps();
    heading.push_back(std::atan2(now.vel.y, now.vel.x));
    ExpectWithinLimits(c, now);
  }
  // Each leg averages ~52 m (26 s); 400 s give ~15 legs.
  EXPECT_GE(waypoint_changes, 6);
  int turns = 0;
  for (size_t i = 6; i < heading.size(); ++i) {
    turns += std::fabs(WrapAngle(heading[i] - heading[i - 6])) > kPi / 4;
  }
  EXPECT_GE(turns, waypoint_changes);  // a turn spans several steps
  EXPECT_GT(moving, 0.9 * steps);
}

TEST(ThreatMotionTest, ErraticJinks) {
  const config::EnvConfig c = OneThreatConfig();
  UavEnv env(c);
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  env.mutable_threats()[0] = MakeThreat(0, {50.0, 50.0}, Intent::kErratic);
  PlaceUav(&env, kCorner, 0.0, 0.0, {90.0, 90.0}, obs);
  int direction_changes = 0;
  Vec2 prev_acc;
  const int steps = 400;  // 200 s, ~130 jinks of mean 1.5 s
  for (int i = 0; i < steps; ++i) {
    env.Step(kHover, obs);
    const Threat& now = env.threats()[0];
    if (i > 0 && Length(now.acc) > 0.1 && Length(prev_acc) > 0.1) {
      direction_changes += Cosine(now.acc, prev_acc) < 0.5;  // > 60 degrees
    }
    prev_acc = now.acc;
    ExpectWithinLimits(c, now);
  }
  EXPECT_GE(direction_changes, 50);
  EXPECT_LE(direction_changes, 130);
}

struct SwitchStats {
  int switches = 0;
  double threat_seconds = 0.0;
  int occupancy[kNumIntents] = {};
};
SwitchStats CountSwitches(const config::EnvConfig& c, int steps) {
  UavEnv env(c);
  float obs[kMaxObsDim];
  env.Reset(3, obs);
  PlaceUav(&env, kCorner, 0.0, 0.0, {90.0, 90.0}, obs);
  SwitchStats s;
  std::vector<Intent> before(env.threats().size());
  for (int i = 0; i < steps; ++i) {
    for (size_t k = 0; k < before.size(); ++k) before[k] = env.threats()[k].intent;
    env.Step(kHover, obs);
    for (size_t k = 0; k < before.size(); ++k) {
      s.switches += env.threats()[k].intent != before[k];
      ++s.occupancy[static_cast<int>(env.threats()[k].intent)];
      s.threat_seconds += c.dt_s();
    }
  }
  return s;
}

TEST(ThreatMotionTest, IntentsSwitchAtTheConfiguredRate) {
  config::EnvConfig c = ArenaConfig(0, 5);
  c.set_max_steps(100000);
  c.mutable_threat()->set_mean_dwell_s(5.0);
  const SwitchStats s = CountSwitches(c, 4000);
  // 10000 threat-seconds at 1/5 s: 2000 switches, Poisson std 45.
  EXPECT_NEAR(s.switches / s.threat_seconds, 0.2, 0.2 * 0.08);
  for (int k = 0; k < kNumIntents; ++k) {
    EXPECT_NEAR(s.occupancy[k] / 20000.0, 0.2, 0.05) << IntentName(static_cast<Intent>(k));
  }
}

TEST(ThreatMotionTest, SingleWeightGivesOnlyThatIntent) {
  config::EnvConfig c = ArenaConfig(0, 5);
  c.set_max_steps(100000);
  c.mutable_threat()->set_mean_dwell_s(2.0);
  for (double w : {0.0, 0.0, 1.0, 0.0, 0.0}) c.mutable_threat()->add_intent_weights(w);
  const SwitchStats s = CountSwitches(c, 1000);
  EXPECT_EQ(s.occupancy[static_cast<int>(Intent::kPatrol)], 5000);
  EXPECT_EQ(s.switches, 0);
}

TEST(ThreatMotionTest, InitialIntentFollowsTheWeights) {
  config::EnvConfig c = ArenaConfig(0, 5);
  for (double w : {1.0, 3.0, 0.0, 0.0, 1.0}) c.mutable_threat()->add_intent_weights(w);
  UavEnv env(c);
  float obs[kMaxObsDim];
  int counts[kNumIntents] = {};
  const int resets = 2000;
  for (int seed = 0; seed < resets; ++seed) {
    env.Reset(seed, obs);
    for (const Threat& t : env.threats()) ++counts[static_cast<int>(t.intent)];
  }
  const double n = resets * 5.0;
  EXPECT_NEAR(counts[0] / n, 0.2, 0.02);
  EXPECT_NEAR(counts[1] / n, 0.6, 0.02);
  EXPECT_EQ(counts[2], 0);
  EXPECT_EQ(counts[3], 0);
  EXPECT_NEAR(counts[4] / n, 0.2, 0.02);
}

}  // namespace
}  // namespace dtd3::env
