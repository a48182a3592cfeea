#include "common/planners/apf_planner.h"

#include <gtest/gtest.h>

#include "common/config/config.h"
#include "common/eval/evaluator.h"

namespace dtd3::planners {
namespace {

using eval::Aggregate;
using eval::EvalOptions;
using eval::EvalResult;
using eval::Evaluate;

config::EnvConfig EmptyArena() {
  config::Config c = config::LoadConfig("", {"env.static_obstacles=0", "env.dynamic_obstacles=0"});
  return c.env();
}

TEST(ApfPlannerTest, ReachesTheGoalInAnEmptyArena) {
  const config::EnvConfig env = EmptyArena();
  ApfPlanner apf(env);
  EvalOptions options;
  options.episodes = 40;
  options.seed = 3;
  const EvalResult result = Evaluate(env, &apf, options);
  const report::EvalReport r = Aggregate(result.episodes);
  EXPECT_GE(r.success_rate(), 0.95);
  // A straight flight of >= 60 m at <= 3 m/s takes >= 20 s.
  EXPECT_GE(r.flight_time_s(), 20.0);
}

TEST(ApfPlannerTest, AvoidsStaticObstaclesBetterThanGoingStraight) {
  config::Config c =
      config::LoadConfig("", {"env.static_obstacles=3", "env.dynamic_obstacles=0", "env.sensor.noise=OFF"});
  ApfPlanner apf(c.env());
  ApfParams straight_params;
  straight_params.repulsion = 0.0;
  ApfPlanner straight(c.env(), straight_params);
  EvalOptions options;
  options.episodes = 100;
  const double apf_collisions = Aggregate(Evaluate(c.env(), &apf, options).episodes).collision_rate();
  const double straight_collisions = Aggregate(Evaluate(c.env(), &straight, options).episodes).collision_rate();
  EXPECT_LT(apf_collisions, straight_collisions);
  EXPECT_GT(straight_collisions, 0.05);  // the obstacles do lie in the way sometimes
}

}  // namespace
}  // namespace dtd3::planners
