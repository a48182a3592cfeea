#include "common/eval/evaluator.h"

#include <gtest/gtest.h>

#include "common/config/config.h"
#include "common/planners/apf_planner.h"

namespace dtd3::eval {
namespace {

env::EpisodeMetrics Episode(env::Outcome outcome, double flight, double traj, double energy, double cost) {
  env::EpisodeMetrics m;
  m.outcome = outcome;
  m.flight_time_s = flight;
  m.trajectory_m = traj;
  m.energy = energy;
  m.episode_cost = cost;
  return m;
}

TEST(AggregateTest, RatesOverAllEfficiencyOverSuccesses) {
  const std::vector<env::EpisodeMetrics> eps = {
      Episode(env::Outcome::kGoal, 10, 20, 1, 0), Episode(env::Outcome::kGoal, 30, 40, 3, 2),
      Episode(env::Outcome::kCollision, 99, 99, 99, 5), Episode(env::Outcome::kTimeout, 250, 10, 50, 1)};
  const report::EvalReport r = Aggregate(eps);
  EXPECT_EQ(r.episodes(), 4);
  EXPECT_DOUBLE_EQ(r.success_rate(), 0.5);
  EXPECT_DOUBLE_EQ(r.collision_rate(), 0.25);
  EXPECT_DOUBLE_EQ(r.timeout_rate(), 0.25);
  EXPECT_DOUBLE_EQ(r.out_of_bounds_rate(), 0.0);
  EXPECT_DOUBLE_EQ(r.flight_time_s(), 20.0);
  EXPECT_DOUBLE_EQ(r.trajectory_m(), 30.0);
  EXPECT_DOUBLE_EQ(r.energy(), 2.0);
  EXPECT_DOUBLE_EQ(r.mean_cost(), 2.0);
}

TEST(AggregateTest, NoSuccessGivesZeroEfficiency) {
  const report::EvalReport r = Aggregate({Episode(env::Outcome::kCollision, 5, 5, 5, 1)});
  EXPECT_DOUBLE_EQ(r.success_rate(), 0.0);
  EXPECT_DOUBLE_EQ(r.flight_time_s(), 0.0);
}

config::EnvConfig EmptyArena() {
  config::Config c = config::LoadConfig("", {"env.static_obstacles=0", "env.dynamic_obstacles=0"});
  return c.env();
}

TEST(EvaluatorTest, ApfReachesTheGoalInAnEmptyArena) {
  const config::EnvConfig env = EmptyArena();
  planners::ApfPlanner apf(env);
  EvalOptions options;
  options.episodes = 40;
  options.seed = 3;
  const EvalResult result = Evaluate(env, &apf, options);
  const report::EvalReport r = Aggregate(result.episodes);
  EXPECT_GE(r.success_rate(), 0.95);
  // A straight flight of >= 60 m at <= 3 m/s takes >= 20 s.
  EXPECT_GE(r.flight_time_s(), 20.0);
}

TEST(EvaluatorTest, ApfAvoidsStaticObstaclesBetterThanGoingStraight) {
  config::Config c =
      config::LoadConfig("", {"env.static_obstacles=3", "env.dynamic_obstacles=0", "env.sensor.noise=OFF"});
  planners::ApfPlanner apf(c.env());
  planners::ApfParams straight_params;
  straight_params.repulsion = 0.0;
  planners::ApfPlanner straight(c.env(), straight_params);
  EvalOptions options;
  options.episodes = 100;
  const double apf_collisions = Aggregate(Evaluate(c.env(), &apf, options).episodes).collision_rate();
  const double straight_collisions = Aggregate(Evaluate(c.env(), &straight, options).episodes).collision_rate();
  EXPECT_LT(apf_collisions, straight_collisions);
  EXPECT_GT(straight_collisions, 0.05);  // the obstacles do lie in the way sometimes
}

TEST(EvaluatorTest, ResultDoesNotDependOnTheNumberOfCopies) {
  const config::Config c = config::LoadConfig("", {"env.dynamic_obstacles=3"});
  planners::ApfPlanner apf(c.env());
  EvalOptions one;
  one.episodes = 12;
  one.num_envs = 1;
  EvalOptions many = one;
  many.num_envs = 5;
  const EvalResult a = Evaluate(c.env(), &apf, one);
  const EvalResult b = Evaluate(c.env(), &apf, many);
  for (int e = 0; e < one.episodes; ++e) {
    EXPECT_EQ(a.episodes[e].steps, b.episodes[e].steps) << e;
    EXPECT_EQ(a.episodes[e].outcome, b.episodes[e].outcome) << e;
    EXPECT_DOUBLE_EQ(a.episodes[e].trajectory_m, b.episodes[e].trajectory_m) << e;
  }
}

TEST(EvaluatorTest, TracesFollowTheEpisode) {
  const config::Config c = config::LoadConfig("", {"env.dynamic_obstacles=2"});
  planners::ApfPlanner apf(c.env());
  EvalOptions options;
  options.episodes = 3;
  options.trace_episodes = 2;
  const EvalResult r = Evaluate(c.env(), &apf, options);
  ASSERT_EQ(r.traces.size(), 2u);
  for (const auto& t : r.traces) {
    EXPECT_EQ(static_cast<int>(t.uav.size()), t.metrics.steps + 1);
    ASSERT_EQ(t.threats.size(), 2u);
    EXPECT_EQ(t.threats[0].size(), t.uav.size());
    double length = 0;
    for (size_t i = 1; i < t.uav.size(); ++i) length += env::Norm(t.uav[i] - t.uav[i - 1]);
    EXPECT_NEAR(length, t.metrics.trajectory_m, 1e-6);
  }
}

}  // namespace
}  // namespace dtd3::eval
