#include "common/planners/mpc_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "common/config/config.h"
#include "common/env/uav_env.h"
#include "common/eval/evaluator.h"
#include "common/planners/apf_planner.h"

namespace dtd3::planners {
namespace {

config::Config Preset(const std::string& name, const std::vector<std::string>& overrides = {}) {
  return config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/" + name + ".textproto", overrides);
}

double AngleDiff(double a, double b) { return std::fabs(std::remainder(a - b, 2 * 3.14159265358979323846)); }

TEST(MpcPlannerTest, BeatsTheApfOnS1d1WithoutSensorNoise) {
  const config::Config c = Preset("s1d1", {"env.sensor.noise=OFF"});
  eval::EvalOptions options;
  options.episodes = 40;
  options.seed = 1;
  ApfPlanner apf(c.env());
  MpcPlanner mpc(c.env(), c.mpc());
  const double apf_success = eval::Aggregate(eval::Evaluate(c.env(), &apf, options).episodes).success_rate();
  const double mpc_success = eval::Aggregate(eval::Evaluate(c.env(), &mpc, options).episodes).success_rate();
  EXPECT_GT(mpc_success, apf_success);
  EXPECT_GE(mpc_success, 0.9);
}

TEST(MpcPlannerTest, ResultDoesNotDependOnTheNumberOfCopies) {
  const config::Config c = Preset("s3d3");
  MpcPlanner mpc(c.env(), c.mpc());
  eval::EvalOptions one;
  one.episodes = 6;
  one.num_envs = 1;
  eval::EvalOptions many = one;
  many.num_envs = 4;
  const eval::EvalResult a = eval::Evaluate(c.env(), &mpc, one);
  const eval::EvalResult b = eval::Evaluate(c.env(), &mpc, many);
  for (int e = 0; e < one.episodes; ++e) {
    EXPECT_EQ(a.episodes[e].steps, b.episodes[e].steps) << e;
    EXPECT_EQ(a.episodes[e].outcome, b.episodes[e].outcome) << e;
  }
}

// Steps `env` with the planner as copy `copy` for `steps` ticks.
void Fly(MpcPlanner* mpc, env::UavEnv* env, int copy, int steps, float* obs) {
  for (int t = 0; t < steps && !env->done(); ++t) {
    float action[2];
    mpc->ActCopies(obs, &copy, 1, action);
    env->Step(action, obs);
  }
}

TEST(MpcPlannerTest, DeadReckonedHeadingAndSpeedFollowTheTruth) {
  // The paper's layout has no heading: the planner dead-reckons it.
  const config::Config c = Preset("s3d5", {"env.observation=PAPER"});
  MpcPlanner mpc(c.env(), c.mpc());
  env::UavEnv env(c.env());
  float obs[env::kMaxObsDim];
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    env.Reset(seed, obs);
    mpc.BeginEpisode(0);
    Fly(&mpc, &env, 0, 20, obs);
    if (env.done()) continue;
    // The estimate is that of the state the last observation was taken in
    // minus the last action: fly one more observation-only check.
    float action[2];
    const int copy = 0;
    mpc.ActCopies(obs, &copy, 1, action);
    const MpcCopyEstimate e = mpc.estimate(0);
    EXPECT_LT(AngleDiff(e.heading_rad, env.uav().heading_rad), 0.05) << seed;
    // Speed after the action just taken (dead-reckoned ahead).
    const double expected_speed =
        std::clamp(env.uav().speed_mps + action[0] * c.env().u_max_mps2() * c.env().dt_s(), 0.0, c.env().v_max_mps());
    EXPECT_NEAR(e.speed_mps, expected_speed, 1e-6) << seed;
    EXPECT_EQ(e.tracks, 5) << seed;
  }
}

TEST(MpcPlannerTest, ReadsTheHeadingWhenTheLayoutHasIt) {
  const config::Config c = Preset("s3d5", {"env.observation=WITH_HEADING_AND_RADII"});
  MpcPlanner mpc(c.env(), c.mpc());
  EXPECT_EQ(mpc.obs_dim(), env::kObsDimWithHeadingAndRadii);
  env::UavEnv env(c.env());
  float obs[env::kMaxObsDim], action[2];
  env.Reset(2, obs);
  mpc.BeginEpisode(0);
  Fly(&mpc, &env, 0, 10, obs);
  ASSERT_FALSE(env.done());
  mpc.Act(obs, 1, action);
  EXPECT_LT(AngleDiff(mpc.estimate(0).heading_rad, env.uav().heading_rad), 1e-5);
}

TEST(MpcPlannerTest, BeginEpisodeClearsOnlyThatCopysState) {
  const config::Config c = Preset("s3d3");
  MpcPlanner mpc(c.env(), c.mpc());
  env::UavEnv env0(c.env()), env1(c.env());
  float obs0[env::kMaxObsDim], obs1[env::kMaxObsDim];
  env0.Reset(11, obs0);
  env1.Reset(12, obs1);
  mpc.BeginEpisode(0);
  mpc.BeginEpisode(1);
  Fly(&mpc, &env0, 0, 8, obs0);
  Fly(&mpc, &env1, 1, 8, obs1);
  const MpcCopyEstimate before1 = mpc.estimate(1);
  ASSERT_EQ(mpc.estimate(0).steps, 8);
  EXPECT_EQ(mpc.estimate(0).tracks, 3);
  EXPECT_GT(mpc.estimate(0).speed_mps, 0.0);
  EXPECT_TRUE(mpc.estimate(0).warm_start);

  mpc.BeginEpisode(0);
  const MpcCopyEstimate after0 = mpc.estimate(0);
  EXPECT_EQ(after0.steps, 0);
  EXPECT_EQ(after0.tracks, 0);
  EXPECT_EQ(after0.speed_mps, 0.0);
  EXPECT_FALSE(after0.warm_start);
  const MpcCopyEstimate after1 = mpc.estimate(1);
  EXPECT_EQ(after1.steps, before1.steps);
  EXPECT_EQ(after1.tracks, before1.tracks);
  EXPECT_EQ(after1.speed_mps, before1.speed_mps);
  EXPECT_EQ(after1.heading_rad, before1.heading_rad);

  // The next episode of copy 0 starts from its own first observation.
  env0.Reset(13, obs0);
  Fly(&mpc, &env0, 0, 1, obs0);
  EXPECT_EQ(mpc.estimate(0).steps, 1);
  EXPECT_EQ(mpc.estimate(0).tracks, 3);
}

TEST(MpcPlannerTest, AChangedGoalStartsANewEpisodeWithoutBeginEpisode) {
  const config::Config c = Preset("s1d1");
  MpcPlanner mpc(c.env(), c.mpc());
  env::UavEnv env(c.env());
  float obs[env::kMaxObsDim];
  env.Reset(3, obs);
  Fly(&mpc, &env, 0, 5, obs);
  EXPECT_EQ(mpc.estimate(0).steps, 5);
  env.Reset(4, obs);
  Fly(&mpc, &env, 0, 1, obs);
  EXPECT_EQ(mpc.estimate(0).steps, 1);
}

TEST(MpcPlannerTest, OracleReadsTheGroundTruth) {
  const config::Config c = Preset("s3d2");
  MpcPlanner oracle(c.env(), c.mpc(), MpcPlanner::Mode::kOracle);
  EXPECT_EQ(oracle.name(), "mpc-oracle");
  std::vector<env::UavEnv> envs(1, env::UavEnv(c.env()));
  float obs[env::kMaxObsDim], action[2];
  envs[0].Reset(5, obs);
  EXPECT_DEATH(oracle.Act(obs, 1, action), "check failed");
  oracle.AttachGroundTruth(envs.data(), 1);
  oracle.BeginEpisode(0);
  for (int t = 0; t < 5; ++t) {
    oracle.Act(obs, 1, action);
    EXPECT_EQ(oracle.estimate(0).pos.x, envs[0].uav().pos.x);
    envs[0].Step(action, obs);
  }
  oracle.Act(obs, 1, action);
  EXPECT_DOUBLE_EQ(oracle.estimate(0).heading_rad, envs[0].uav().heading_rad);
  oracle.AttachGroundTruth(nullptr, 0);
  EXPECT_DEATH(oracle.Act(obs, 1, action), "check failed");
}

}  // namespace
}  // namespace dtd3::planners
