#include "common/env/threat_motion.h"

#include <algorithm>

#include "common/env/geometry.h"
#include "common/util/check.h"

namespace dtd3::env {
namespace {

// Limit on intent switches in one step (a tiny mean_dwell_s would otherwise
// spin); past it the schedule restarts from now.
constexpr int kMaxSwitchesPerStep = 16;

Vec2 RandomDirection(Rng* rng) {
  const double angle = rng->Uniform(-kPi, kPi);
  return {std::cos(angle), std::sin(angle)};
}

Vec2 ClampToArena(const ThreatParams& p, Vec2 v) {
  const double lo = p.radius_m, hi = p.arena_m - p.radius_m;
  return {std::clamp(v.x, lo, hi), std::clamp(v.y, lo, hi)};
}

Vec2 RandomPatrolPoint(const ThreatParams& p, Rng* rng) {
  return {rng->Uniform(p.radius_m, p.arena_m - p.radius_m), rng->Uniform(p.radius_m, p.arena_m - p.radius_m)};
}

Vec2 RandomLoiterPoint(const ThreatParams& p, Vec2 goal, Rng* rng) {
  const double r = kLoiterPointFraction * p.loiter_radius_m * std::sqrt(rng->Uniform());
  return ClampToArena(p, goal + r * RandomDirection(rng));
}

}  // namespace

ThreatParams ThreatParams::FromConfig(const config::EnvConfig& config) {
  const config::ThreatConfig& t = config.threat();
  ThreatParams p;
  p.arena_m = config.arena_size_m();
  p.dt_s = config.dt_s();
  p.radius_m = t.radius_m();
  p.max_speed_mps = t.max_speed_mps();
  p.max_accel_mps2 = t.max_accel_mps2();
  p.mean_dwell_s = t.mean_dwell_s();
  p.loiter_radius_m = t.ambush_loiter_radius_m();
  p.trigger_m = t.ambush_trigger_m();
  p.waypoint_tolerance_m = t.patrol_waypoint_tolerance_m();
  p.max_lead_s = t.intercept_max_lead_s();
  DTD3_CHECK(t.intent_weights_size() == 0 || t.intent_weights_size() == kNumIntents)
      << "threat.intent_weights must be empty or have 5 entries";
  for (int i = 0; i < kNumIntents; ++i) {
    p.weights[i] = t.intent_weights_size() == 0 ? 1.0 : t.intent_weights(i);
  }
  return p;
}

Intent DrawIntent(const ThreatParams& params, Intent current, bool exclude, Rng* rng) {
  const int skip = static_cast<int>(current);
  double total = 0.0;
  for (int i = 0; i < kNumIntents; ++i) {
    if (!(exclude && i == skip)) total += params.weights[i];
  }
  if (total <= 0.0) return current;  // only the current intent is allowed
  double u = rng->Uniform() * total;
  int last = -1;
  for (int i = 0; i < kNumIntents; ++i) {
    if ((exclude && i == skip) || params.weights[i] <= 0.0) continue;
    last = i;
    if (u < params.weights[i]) return static_cast<Intent>(i);
    u -= params.weights[i];
  }
  return static_cast<Intent>(last);  // rounding at the top end
}

void EnterIntent(const ThreatParams& params, Intent intent, const ThreatContext& ctx, Threat* threat, Rng* rng) {
  threat->intent = intent;
  threat->triggered = false;
  switch (intent) {
    case Intent::kPatrol:
      threat->waypoint = RandomPatrolPoint(params, rng);
      break;
    case Intent::kAmbush:
      threat->waypoint = RandomLoiterPoint(params, ctx.goal, rng);
      break;
    case Intent::kErratic:
      threat->next_jink_s = ctx.time_s;  // jink at once
      break;
    case Intent::kPursuit:
    case Intent::kIntercept:
      break;
  }
}

void StepThreat(const ThreatParams& params, const ThreatContext& ctx, Threat* threat, Rng* rng) {
  Threat& t = *threat;
  for (int n = 0; ctx.time_s >= t.next_switch_s; ++n) {
    if (n == kMaxSwitchesPerStep) {
      t.next_switch_s = ctx.time_s + rng->Exponential(params.mean_dwell_s);
      break;
    }
    EnterIntent(params, DrawIntent(params, t.intent, /*exclude=*/true, rng), ctx, &t, rng);
    t.next_switch_s += rng->Exponential(params.mean_dwell_s);
  }

  const double s = params.max_speed_mps;
  const double dt = params.dt_s;
  Vec2 acc;
  bool steer = true;
  Vec2 v_des;
  switch (t.intent) {
    case Intent::kPursuit:
      v_des = Towards(t.pos, ctx.uav_pos, s);
      break;
    case Intent::kIntercept: {
      const double lead = InterceptTime(ctx.uav_pos - t.pos, ctx.uav_vel, s, params.max_lead_s);
      v_des = Towards(t.pos, ctx.uav_pos + lead * ctx.uav_vel, s);
      break;
    }
    case Intent::kPatrol:
      if (Distance(t.pos, t.waypoint) <= params.waypoint_tolerance_m) {
        t.waypoint = RandomPatrolPoint(params, rng);
      }
      v_des = Towards(t.pos, t.waypoint, s);
      break;
    case Intent::kErratic:
      if (ctx.time_s >= t.next_jink_s) {
        t.jink_acc = params.max_accel_mps2 * RandomDirection(rng);
        t.next_jink_s = ctx.time_s + rng->Exponential(kJinkMeanS);
      }
      acc = t.jink_acc;
      steer = false;
      break;
    case Intent::kAmbush: {
      if (!t.triggered && Distance(t.pos, ctx.uav_pos) <= params.trigger_m) t.triggered = true;
      if (t.triggered) {
        v_des = Towards(t.pos, ctx.uav_pos, s);
        break;
      }
      const double loiter_tol = (1.0 - kLoiterPointFraction) * params.loiter_radius_m;
      if (Distance(t.pos, t.waypoint) <= loiter_tol || Distance(t.waypoint, ctx.goal) > params.loiter_radius_m) {
        t.waypoint = RandomLoiterPoint(params, ctx.goal, rng);
      }
      const bool outside = Distance(t.pos, ctx.goal) > params.loiter_radius_m;
      v_des = Towards(t.pos, t.waypoint, outside ? s : kLoiterSpeedFraction * s);
      break;
    }
  }
  if (steer) acc = ClampLength((1.0 / dt) * (v_des - t.vel), params.max_accel_mps2);

  // Projection onto the speed disc is non-expansive, so the effective
  // acceleration stays within max_accel.
  const Vec2 vel = ClampLength(t.vel + dt * acc, s);
  t.acc = (1.0 / dt) * (vel - t.vel);
  t.vel = vel;
  t.pos = t.pos + dt * vel;

  // Reflect off the walls, keeping the disc inside the arena.
  const double lo = params.radius_m, hi = params.arena_m - params.radius_m;
  if (t.pos.x < lo) {
    t.pos.x = std::min(2.0 * lo - t.pos.x, hi);
    t.vel.x = std::fabs(t.vel.x);
    t.jink_acc.x = std::fabs(t.jink_acc.x);
  } else if (t.pos.x > hi) {
    t.pos.x = std::max(2.0 * hi - t.pos.x, lo);
    t.vel.x = -std::fabs(t.vel.x);
    t.jink_acc.x = -std::fabs(t.jink_acc.x);
  }
  if (t.pos.y < lo) {
    t.pos.y = std::min(2.0 * lo - t.pos.y, hi);
    t.vel.y = std::fabs(t.vel.y);
    t.jink_acc.y = std::fabs(t.jink_acc.y);
  } else if (t.pos.y > hi) {
    t.pos.y = std::max(2.0 * hi - t.pos.y, lo);
    t.vel.y = -std::fabs(t.vel.y);
    t.jink_acc.y = -std::fabs(t.jink_acc.y);
  }
}

}  // namespace dtd3::env
