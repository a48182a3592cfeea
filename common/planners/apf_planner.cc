#include "common/planners/apf_planner.h"

#include <algorithm>
#include <cmath>

#include "common/env/types.h"
#include "common/env/uav_env.h"

namespace dtd3::planners {
namespace {

constexpr double kPi = 3.14159265358979323846;

double WrapAngle(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

ApfPlanner::ApfPlanner(const config::EnvConfig& env, ApfParams params)
    : env_(env), params_(params), obs_dim_(env::ObservationDim(env)) {}

int ApfPlanner::obs_dim() const { return obs_dim_; }
int ApfPlanner::act_dim() const { return env::kActDim; }

void ApfPlanner::Act(const float* obs, int n, float* actions) {
  // Reads only the paper's first 29 values of each row.
  for (int i = 0; i < n; ++i) ActOne(obs + i * obs_dim_, actions + i * env::kActDim);
}

void ApfPlanner::ActOne(const float* obs, float* action) const {
  const double arena = env_.arena_size_m();
  const double v_max = env_.v_max_mps();
  // Attraction: the unit direction to the goal.
  double fx = params_.attraction * obs[env::kObsGoalDir];
  double fy = params_.attraction * obs[env::kObsGoalDir + 1];
  double closest_m = 1e9;
  auto repel = [&](const float* rel, double influence_m) {
    if (std::fabs(rel[0]) > 1.0 || std::fabs(rel[1]) > 1.0) return;  // sentinel slot
    const double dx = rel[0] * arena;
    const double dy = rel[1] * arena;
    const double d = std::max(std::hypot(dx, dy), 1e-3);
    closest_m = std::min(closest_m, d);
    if (d >= influence_m) return;
    // Classical Khatib repulsion, pushing away from the obstacle centre.
    const double mag = params_.repulsion * (1.0 / d - 1.0 / influence_m) / (d * d) * influence_m;
    fx -= mag * dx / d;
    fy -= mag * dy / d;
  };
  for (int k = 0; k < env::kStaticSlots; ++k) repel(obs + env::kObsStatic + 2 * k, params_.static_influence_m);
  for (int k = 0; k < env::kDynamicSlots; ++k) repel(obs + env::kObsDynamic + 2 * k, params_.dynamic_influence_m);

  const double vx = obs[env::kObsUavVel] * v_max;
  const double vy = obs[env::kObsUavVel + 1] * v_max;
  const double speed = std::hypot(vx, vy);
  const double desired = std::atan2(fy, fx);
  double turn = 0.0;
  double target_speed = params_.cruise_fraction * v_max;
  if (speed > 0.05) {
    const double error = WrapAngle(desired - std::atan2(vy, vx));
    turn = params_.heading_gain * error / env_.w_max_radps();
    // Slow down while the heading is far off, so turns stay tight.
    target_speed *= std::clamp(std::cos(error), 0.15, 1.0);
  }
  const double accel = (target_speed - speed) / (env_.dt_s() * env_.u_max_mps2());
  action[0] = static_cast<float>(std::clamp(accel, -1.0, 1.0));
  action[1] = static_cast<float>(std::clamp(turn, -1.0, 1.0));
}

}  // namespace dtd3::planners
