#include "common/env/uav_env.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/env/geometry.h"
#include "common/util/check.h"

namespace dtd3::env {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Rejection-sampling budgets of the episode layout. Static obstacles may
// overlap each other after kStaticNoOverlapAttempts failed tries.
constexpr int kStaticNoOverlapAttempts = 1000;
constexpr int kPlacementAttempts = 100000;

// Normalised action component: clipped to [-1, 1], NaN -> 0.
double SanitizeAction(float a) {
  if (std::isnan(a)) return 0.0;
  return std::clamp(static_cast<double>(a), -1.0, 1.0);
}

}  // namespace

UavEnv::UavEnv(const config::EnvConfig& config)
    : config_(config),
      threat_params_(ThreatParams::FromConfig(config)),
      sensor_params_(SensorParams::FromConfig(config)),
      obs_dim_(ObservationDim(config)) {
  p_.arena_m = config.arena_size_m();
  p_.dt_s = config.dt_s();
  p_.v_min = config.v_min_mps();
  p_.v_max = config.v_max_mps();
  p_.u_max = config.u_max_mps2();
  p_.w_max = config.w_max_radps();
  p_.uav_radius_m = config.uav_radius_m();
  p_.goal_radius_m = config.goal_radius_m();
  p_.max_steps = config.max_steps();
  const config::RewardConfig& r = config.reward();
  p_.r_goal = r.goal();
  p_.r_crash = r.crash();
  p_.r_out = r.out_of_bounds();
  p_.shaping_per_m = r.shaping_per_m();
  p_.edge_band_m = r.edge_band_m();
  p_.edge_penalty = r.edge_penalty();
  p_.risk_distance_m = r.risk_distance_m();
  p_.risk_penalty = r.risk_penalty();
  p_.step_cost = r.step_cost();
  p_.safety_margin_m = config.cost().safety_margin_m();
  DTD3_CHECK(config.static_obstacles() >= 0 && config.dynamic_obstacles() >= 0) << "obstacle counts must be >= 0";
}

void UavEnv::PlaceWorld() {
  const double arena = p_.arena_m;
  const double margin = config_.spawn_margin_m();
  const double min_sg = config_.min_start_goal_distance_m();

  uav_ = UavState{};
  bool placed_goal = false;
  for (int attempt = 0; attempt < kPlacementAttempts && !placed_goal; ++attempt) {
    uav_.pos = {rng_.Uniform(margin, arena - margin), rng_.Uniform(margin, arena - margin)};
    goal_ = {rng_.Uniform(margin, arena - margin), rng_.Uniform(margin, arena - margin)};
    placed_goal = Distance(goal_, uav_.pos) >= min_sg;
  }
  DTD3_CHECK(placed_goal) << "cannot place start and goal; is the config feasible?";
  const Vec2 to_goal = goal_ - uav_.pos;
  uav_.heading_rad = WrapAngle(std::atan2(to_goal.y, to_goal.x) + rng_.Uniform(-kHeadingJitterRad, kHeadingJitterRad));
  uav_.speed_mps = 0.0;

  const double clearance = config_.static_clearance_m();
  const double r_min = config_.static_radius_min_m(), r_max = config_.static_radius_max_m();
  statics_.resize(statics_override_ >= 0 ? statics_override_ : config_.static_obstacles());
  for (size_t i = 0; i < statics_.size(); ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < kPlacementAttempts && !placed; ++attempt) {
      const double r = rng_.Uniform(r_min, r_max);
      const Vec2 c{rng_.Uniform(r, arena - r), rng_.Uniform(r, arena - r)};
      if (Distance(c, uav_.pos) - r - p_.uav_radius_m < clearance) continue;
      if (Distance(c, goal_) - r - p_.uav_radius_m < clearance) continue;
      bool overlaps = false;
      if (attempt < kStaticNoOverlapAttempts) {
        for (size_t j = 0; j < i && !overlaps; ++j) {
          overlaps = Distance(c, statics_[j].pos) < r + statics_[j].radius_m;
        }
      }
      if (overlaps) continue;
      statics_[i] = {c, r};
      placed = true;
    }
    DTD3_CHECK(placed) << "cannot place a static obstacle; is the config feasible?";
  }

  const double rt = threat_params_.radius_m;
  const double spawn_min = config_.threat().spawn_min_distance_m();
  const ThreatContext ctx = MakeThreatContext();
  int num_threats = threats_override_ >= 0 ? threats_override_ : config_.dynamic_obstacles();
  if (threat_presence_ < 1.0) {  // training curriculum: no draws (and identical episodes) at 1
    int present = 0;
    for (int i = 0; i < num_threats; ++i) present += rng_.Uniform() < threat_presence_;
    num_threats = present;
  }
  threats_.resize(num_threats);
  for (size_t i = 0; i < threats_.size(); ++i) {
    Threat t;
    t.track_id = static_cast<int>(i);
    t.radius_m = rt;
    bool placed = false;
    for (int attempt = 0; attempt < kPlacementAttempts && !placed; ++attempt) {
      t.pos = {rng_.Uniform(rt, arena - rt), rng_.Uniform(rt, arena - rt)};
      if (Distance(t.pos, uav_.pos) < spawn_min) continue;
      bool inside = false;
      for (const StaticObstacle& s : statics_) {
        inside = inside || Distance(t.pos, s.pos) < s.radius_m + rt;
      }
      placed = !inside;
    }
    DTD3_CHECK(placed) << "cannot place a threat; is the config feasible?";
    EnterIntent(threat_params_, DrawIntent(threat_params_, Intent::kPursuit, false, &rng_), ctx, &t, &rng_);
    t.next_switch_s = rng_.Exponential(threat_params_.mean_dwell_s);
    threats_[i] = t;
  }
}

ThreatContext UavEnv::MakeThreatContext() const {
  ThreatContext ctx;
  ctx.uav_pos = uav_.pos;
  ctx.uav_vel = {uav_.speed_mps * std::cos(uav_.heading_rad), uav_.speed_mps * std::sin(uav_.heading_rad)};
  ctx.goal = goal_;
  ctx.time_s = steps_ * p_.dt_s;
  return ctx;
}

double UavEnv::MinGap() const {
  double gap = kInf;
  for (const StaticObstacle& s : statics_) {
    gap = std::min(gap, Distance(uav_.pos, s.pos) - p_.uav_radius_m - s.radius_m);
  }
  for (const Threat& t : threats_) {
    gap = std::min(gap, Distance(uav_.pos, t.pos) - p_.uav_radius_m - t.radius_m);
  }
  return gap;
}

void UavEnv::Reset(uint64_t seed, float* obs) {
  rng_.Seed(seed);
  steps_ = 0;
  done_ = false;
  metrics_ = EpisodeMetrics{};
  PlaceWorld();
  frame_.storm = InitialStorm(sensor_params_, &rng_);
  history_.Reset(static_cast<int>(threats_.size()));
  SampleSensorFrame(sensor_params_, uav_, statics_, threats_, &rng_, &frame_);
  BuildObservation(config_, goal_, frame_, &history_, obs);
  prev_goal_dist_m_ = Distance(uav_.pos, goal_);
  metrics_.min_gap_m = MinGap();
}

void UavEnv::RefreshObservation(float* obs) {
  int max_id = -1;
  for (const Threat& t : threats_) max_id = std::max(max_id, t.track_id);
  history_.Reset(max_id + 1);
  SampleSensorFrame(sensor_params_, uav_, statics_, threats_, &rng_, &frame_);
  BuildObservation(config_, goal_, frame_, &history_, obs);
  prev_goal_dist_m_ = Distance(uav_.pos, goal_);
  metrics_.min_gap_m = steps_ == 0 ? MinGap() : std::min(metrics_.min_gap_m, MinGap());
}

StepResult UavEnv::Step(const float* action, float* obs) {
  DTD3_CHECK(!done_) << "Step called on a finished episode; call Reset first";
  const double a_u = SanitizeAction(action[0]);
  const double a_w = SanitizeAction(action[1]);

  // Threats decide on the state at the start of the step.
  const ThreatContext ctx = MakeThreatContext();

  // Paper eq. 1, in its order (position uses v_t and psi_t).
  const Vec2 prev_pos = uav_.pos;
  const double v = uav_.speed_mps;
  uav_.pos.x += ctx.uav_vel.x * p_.dt_s;
  uav_.pos.y += ctx.uav_vel.y * p_.dt_s;
  uav_.speed_mps = std::clamp(v + a_u * p_.u_max * p_.dt_s, p_.v_min, p_.v_max);
  uav_.heading_rad = WrapAngle(uav_.heading_rad + a_w * p_.w_max * p_.dt_s);

  for (Threat& t : threats_) StepThreat(threat_params_, ctx, &t, &rng_);
  ++steps_;

  // Termination on the new positions.
  bool collision = false;
  double min_gap = kInf;
  for (const StaticObstacle& s : statics_) {
    const double d = Distance(uav_.pos, s.pos);
    collision = collision || d < p_.uav_radius_m + s.radius_m;
    min_gap = std::min(min_gap, d - p_.uav_radius_m - s.radius_m);
  }
  for (const Threat& t : threats_) {
    const double d = Distance(uav_.pos, t.pos);
    collision = collision || d < p_.uav_radius_m + t.radius_m;
    min_gap = std::min(min_gap, d - p_.uav_radius_m - t.radius_m);
  }
  const Vec2 pos = uav_.pos;
  const double arena = p_.arena_m;
  const bool out = pos.x < 0.0 || pos.x > arena || pos.y < 0.0 || pos.y > arena;
  const double goal_dist = Distance(pos, goal_);
  const bool at_goal = goal_dist <= p_.goal_radius_m;

  StepResult result;
  double reward = -p_.step_cost + p_.shaping_per_m * (prev_goal_dist_m_ - goal_dist);
  prev_goal_dist_m_ = goal_dist;
  const double edge_dist = std::min(std::min(pos.x, arena - pos.x), std::min(pos.y, arena - pos.y));
  if (edge_dist < p_.edge_band_m) {
    reward -= p_.edge_penalty * std::min(1.0, (p_.edge_band_m - edge_dist) / p_.edge_band_m);
  }
  if (min_gap < p_.risk_distance_m && p_.risk_distance_m > 0.0) {
    reward -= p_.risk_penalty * (1.0 - std::max(min_gap, 0.0) / p_.risk_distance_m);
  }
  if (collision) {
    result.outcome = Outcome::kCollision;
    reward += p_.r_crash;
  } else if (out) {
    result.outcome = Outcome::kOutOfBounds;
    reward += p_.r_out;
  } else if (at_goal) {
    result.outcome = Outcome::kGoal;
    reward += p_.r_goal;
  } else if (steps_ >= p_.max_steps) {
    result.outcome = Outcome::kTimeout;
  }
  result.terminated = collision || out || at_goal;
  result.truncated = !result.terminated && steps_ >= p_.max_steps;
  const double cost = (collision || min_gap < p_.safety_margin_m) ? 1.0 : 0.0;
  result.reward = static_cast<float>(reward);
  result.cost = static_cast<float>(cost);
  done_ = result.terminated || result.truncated;

  metrics_.outcome = result.outcome;
  metrics_.steps = steps_;
  metrics_.flight_time_s = steps_ * p_.dt_s;
  metrics_.trajectory_m += Distance(pos, prev_pos);
  metrics_.energy += (a_u * a_u + a_w * a_w) * p_.dt_s;
  metrics_.episode_cost += cost;
  metrics_.episode_return += reward;
  metrics_.min_gap_m = std::min(metrics_.min_gap_m, min_gap);

  frame_.storm = NextStorm(sensor_params_, frame_.storm, &rng_);
  SampleSensorFrame(sensor_params_, uav_, statics_, threats_, &rng_, &frame_);
  BuildObservation(config_, goal_, frame_, &history_, obs);
  return result;
}

}  // namespace dtd3::env
