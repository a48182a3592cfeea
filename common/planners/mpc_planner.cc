#include "common/planners/mpc_planner.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "common/env/geometry.h"
#include "common/env/uav_env.h"
#include "common/util/check.h"

namespace dtd3::planners {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Prior std of the initial heading around the goal direction: the env draws
// it uniformly within +-30 degrees (std 0.30 rad).
constexpr double kHeadingPriorStdRad = 0.30;
// Per-tick forgetting of the initial-heading evidence (robustness against
// actions that were not applied exactly).
constexpr double kHeadingForget = 0.95;
// The goal counts as reached in a rollout within this fraction of its radius.
constexpr double kGoalRadiusFraction = 0.9;
// Structured candidates: heading offsets from the goal bearing (rad) and
// from the direction away from the nearest threat.
constexpr double kGoalOffsetsRad[] = {0.0, 0.5, -0.5, 1.0, -1.0, 1.6, -1.6, 2.3, -2.3};
constexpr double kFleeOffsetsRad[] = {0.0, 0.7, -0.7};
constexpr float kConstAccel[] = {1.0f, 0.0f, -1.0f};
constexpr float kConstTurn[] = {0.0f, 0.5f, -0.5f, 1.0f, -1.0f};

bool IsSentinel(const float* rel) { return std::fabs(rel[0]) > 1.0f || std::fabs(rel[1]) > 1.0f; }

uint64_t FloatBits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

}  // namespace

MpcPlanner::MpcPlanner(const config::EnvConfig& env, const config::MpcConfig& mpc, Mode mode)
    : env_(env), mpc_(mpc), mode_(mode), track_params_(TrackFilterParams::FromConfig(env, mpc.track_accel_std_mps2())) {
  DTD3_CHECK(mpc.horizon_steps() > 0 && mpc.samples() > 0 && mpc.iterations() > 0)
      << "mpc: horizon_steps, samples and iterations must be > 0";
  horizon_ = mpc.horizon_steps();
  dt_ = env.dt_s();
  arena_ = env.arena_size_m();
  v_min_ = env.v_min_mps();
  v_max_ = env.v_max_mps();
  u_max_ = env.u_max_mps2();
  w_max_ = env.w_max_radps();
  goal_radius_ = env.goal_radius_m();
  uav_radius_ = env.uav_radius_m();
  threat_radius_ = env.threat().radius_m();
  threat_speed_ = env.threat().max_speed_mps();
  threat_accel_ = env.threat().max_accel_mps2();
  threat_lead_s_ = env.threat().intercept_max_lead_s();
  static_radius_ = mpc.static_radius_m() > 0.0 ? mpc.static_radius_m() : env.static_radius_max_m();
  vel_std_mps_ = env.sensor().noise() == config::SensorConfig::ON ? env.sensor().self_vel_std_mps() : 0.0;
  obs_dim_ = env::ObservationDim(env);
  extended_ = obs_dim_ >= env::kObsDimWithHeadingAndRadii;
  seqs_.assign(static_cast<size_t>(mpc.samples()) * horizon_ * 2, 0.0f);
  best_.assign(static_cast<size_t>(horizon_) * 2, 0.0f);
}

int MpcPlanner::obs_dim() const { return obs_dim_; }
int MpcPlanner::act_dim() const { return env::kActDim; }

MpcPlanner::CopyState& MpcPlanner::Copy(int copy) {
  DTD3_CHECK(copy >= 0) << "mpc: copy id " + std::to_string(copy) + " must be >= 0";
  while (static_cast<int>(copies_.size()) <= copy) {
    CopyState s;
    s.tracks = TrackFilter(track_params_);
    s.warm.assign(static_cast<size_t>(horizon_) * 2, 0.0f);
    copies_.push_back(std::move(s));
  }
  return copies_[copy];
}

void MpcPlanner::BeginEpisode(int copy) {
  CopyState& s = Copy(copy);
  s.fresh = true;
  s.decided = false;
  s.steps = 0;
  s.speed_mps = 0.0;
  s.turned_rad = 0.0;
  s.ev_c = s.ev_s = 0.0;
  s.tracks.Reset();
  s.context = {};
  s.has_warm = false;
}

void MpcPlanner::AttachGroundTruth(const env::UavEnv* copies, int num_copies) {
  truth_ = copies;
  num_truth_ = copies != nullptr ? num_copies : 0;
}

MpcCopyEstimate MpcPlanner::estimate(int copy) const {
  MpcCopyEstimate e;
  if (copy < 0 || copy >= static_cast<int>(copies_.size())) return e;
  const CopyState& s = copies_[copy];
  e.known = true;
  e.steps = s.steps;
  e.pos = s.pos;
  e.speed_mps = s.speed_mps;
  e.heading_rad = s.heading_rad;
  e.tracks = s.tracks.size();
  e.warm_start = s.has_warm;
  return e;
}

void MpcPlanner::Act(const float* obs, int n, float* actions) {
  for (int i = 0; i < n; ++i) ActOne(obs + i * obs_dim_, i, actions + i * env::kActDim);
}

void MpcPlanner::ActCopies(const float* obs, const int* copies, int n, float* actions) {
  for (int i = 0; i < n; ++i) ActOne(obs + i * obs_dim_, copies[i], actions + i * env::kActDim);
}

void MpcPlanner::StartEpisode(const float* obs, CopyState* s) {
  s->fresh = false;
  s->steps = 0;
  s->goal[0] = obs[env::kObsGoalPos];
  s->goal[1] = obs[env::kObsGoalPos + 1];
  s->speed_mps = 0.0;
  s->turned_rad = 0.0;
  const double w0 = 1.0 / (kHeadingPriorStdRad * kHeadingPriorStdRad);
  const double psi_goal = std::atan2(obs[env::kObsGoalDir + 1], obs[env::kObsGoalDir]);
  s->prior_c = w0 * std::cos(psi_goal);
  s->prior_s = w0 * std::sin(psi_goal);
  s->ev_c = s->ev_s = 0.0;
  s->heading_rad = psi_goal;
  s->tracks.Reset();
  s->context = {};
  s->has_warm = false;
  uint64_t seed = env::Mix64(mpc_.seed());
  for (int i = 0; i < env::kObsDim; ++i) seed = env::Mix64(seed ^ FloatBits(obs[i]));
  s->rng.Seed(seed);
}

void MpcPlanner::Observe(const float* obs, CopyState* s, World* w) {
  s->pos = {obs[env::kObsUavPos] * arena_, obs[env::kObsUavPos + 1] * arena_};
  const double vx = obs[env::kObsUavVel] * v_max_, vy = obs[env::kObsUavVel + 1] * v_max_;
  const double observed_speed = std::hypot(vx, vy);
  if (std::fabs(observed_speed - s->speed_mps) > kSpeedResyncMps) s->speed_mps = observed_speed;
  // Initial heading psi0 = (velocity direction) - (turned so far), weighted by
  // the inverse variance of the direction, about speed^2 / vel_std^2.
  s->ev_c *= kHeadingForget;
  s->ev_s *= kHeadingForget;
  const double v = s->speed_mps;
  if (v > 0.0 && observed_speed > 0.0) {
    const double var = std::max(vel_std_mps_ * vel_std_mps_, 1e-6);
    const double weight = v * v / var;
    const double theta = std::atan2(vy, vx) - s->turned_rad;
    s->ev_c += weight * std::cos(theta);
    s->ev_s += weight * std::sin(theta);
  }
  const double psi0 = std::atan2(s->prior_s + s->ev_s, s->prior_c + s->ev_c);
  s->heading_rad = env::WrapAngle(psi0 + s->turned_rad);
  if (extended_) s->heading_rad = std::atan2(obs[env::kObsHeading + 1], obs[env::kObsHeading]);

  env::Vec2 reports[env::kDynamicSlots];
  int m = 0;
  for (int k = 0; k < env::kDynamicSlots; ++k) {
    const float* rel = obs + env::kObsDynamic + 2 * k;
    if (IsSentinel(rel)) continue;
    reports[m++] = {(obs[env::kObsUavPos] + rel[0]) * arena_, (obs[env::kObsUavPos + 1] + rel[1]) * arena_};
  }
  s->tracks.Update(reports, m, s->context);
  // What the threats react to in the coming step.
  s->context.valid = true;
  s->context.uav_pos = s->pos;
  s->context.uav_vel = {s->speed_mps * std::cos(s->heading_rad), s->speed_mps * std::sin(s->heading_rad)};

  w->x = s->pos.x;
  w->y = s->pos.y;
  w->v = s->speed_mps;
  w->psi = s->heading_rad;
  w->gx = obs[env::kObsGoalPos] * arena_;
  w->gy = obs[env::kObsGoalPos + 1] * arena_;
  w->num_statics = 0;
  for (int k = 0; k < env::kStaticSlots; ++k) {
    const float* rel = obs + env::kObsStatic + 2 * k;
    if (IsSentinel(rel)) continue;
    const int i = w->num_statics++;
    w->sx[i] = w->x + rel[0] * arena_;
    w->sy[i] = w->y + rel[1] * arena_;
    const double observed_radius_m = extended_ ? obs[env::kObsStaticRadius + k] * arena_ : 0.0;
    w->sr[i] = uav_radius_ + (observed_radius_m > 0.0 ? observed_radius_m : static_radius_);
  }
  w->num_threats = s->tracks.size();
  for (int i = 0; i < w->num_threats; ++i) {
    const Track& t = s->tracks.track(i);
    w->tx[i] = t.pos.x;
    w->ty[i] = t.pos.y;
    w->tvx[i] = t.vel.x;
    w->tvy[i] = t.vel.y;
    w->tr[i] = uav_radius_ + threat_radius_;
    w->tsp[i] = std::sqrt(t.var_pp);
    w->tsv[i] = std::sqrt(t.var_vv);
    w->tmodel[i] = kConstantVelocity;
    double best_prob = mpc_.hunting_model_threshold();
    for (const int k : {kPursuit, kIntercept}) {
      if (t.model_prob[k] > best_prob) best_prob = t.model_prob[k], w->tmodel[i] = k;
    }
  }
}

void MpcPlanner::ObserveTruth(const env::UavEnv& truth, World* w) {
  const env::UavState& u = truth.uav();
  w->x = u.pos.x;
  w->y = u.pos.y;
  w->v = u.speed_mps;
  w->psi = u.heading_rad;
  w->gx = truth.goal().x;
  w->gy = truth.goal().y;
  const auto& statics = truth.static_obstacles();
  w->num_statics = std::min(static_cast<int>(statics.size()), kMaxStatics);
  for (int i = 0; i < w->num_statics; ++i) {
    w->sx[i] = statics[i].pos.x;
    w->sy[i] = statics[i].pos.y;
    w->sr[i] = uav_radius_ + statics[i].radius_m;
  }
  const auto& threats = truth.threats();
  w->num_threats = std::min(static_cast<int>(threats.size()), kMaxThreats);
  for (int i = 0; i < w->num_threats; ++i) {
    w->tx[i] = threats[i].pos.x;
    w->ty[i] = threats[i].pos.y;
    w->tvx[i] = threats[i].vel.x;
    w->tvy[i] = threats[i].vel.y;
    w->tr[i] = uav_radius_ + threats[i].radius_m;
    w->tsp[i] = w->tsv[i] = 0.0;
    // The true intent picks the model (PURSUIT and a triggered AMBUSH chase the UAV).
    const env::Threat& th = threats[i];
    w->tmodel[i] = kConstantVelocity;
    if (mpc_.hunting_model_threshold() < 1.0) {
      if (th.intent == env::Intent::kPursuit || (th.intent == env::Intent::kAmbush && th.triggered)) {
        w->tmodel[i] = kPursuit;
      } else if (th.intent == env::Intent::kIntercept) {
        w->tmodel[i] = kIntercept;
      }
    }
  }
}

void MpcPlanner::ActOne(const float* obs, int copy, float* action) {
  CopyState& s = Copy(copy);
  if (!s.fresh && (obs[env::kObsGoalPos] != s.goal[0] || obs[env::kObsGoalPos + 1] != s.goal[1])) s.fresh = true;
  if (s.fresh) StartEpisode(obs, &s);
  World w;
  if (mode_ == Mode::kOracle) {
    DTD3_CHECK(truth_ != nullptr && copy < num_truth_)
        << "mpc-oracle: no ground truth attached for copy " + std::to_string(copy) + " (only `dtd3 eval` provides it)";
    ObserveTruth(truth_[copy], &w);
    s.pos = {w.x, w.y};
    s.speed_mps = w.v;
    s.heading_rad = w.psi;
  } else {
    Observe(obs, &s, &w);
  }
  Plan(w, &s, action);
  s.speed_before = s.speed_mps;
  s.turned_before = s.turned_rad;
  s.decided = true;
  DeadReckon(action, &s);
  ++s.steps;
}

void MpcPlanner::DeadReckon(const float* action, CopyState* s) const {
  // Env eq. 1, from the state before the last decision.
  s->speed_mps = std::clamp(s->speed_before + static_cast<double>(action[0]) * u_max_ * dt_, v_min_, v_max_);
  s->turned_rad = s->turned_before + static_cast<double>(action[1]) * w_max_ * dt_;
}

void MpcPlanner::ObserveExecutedActions(const float* actions, int n) {
  for (int i = 0; i < n; ++i) {
    CopyState& s = Copy(i);
    if (s.decided) DeadReckon(actions + i * env::kActDim, &s);
  }
}

void MpcPlanner::HeadingCandidate(const World& w, double offset_rad, bool flee, double fx, double fy,
                                  float* seq) const {
  double x = w.x, y = w.y, v = w.v, psi = w.psi;
  for (int t = 0; t < horizon_; ++t) {
    const double bearing = flee ? std::atan2(y - fy, x - fx) : std::atan2(w.gy - y, w.gx - x);
    const double err = env::WrapAngle(bearing + offset_rad - psi);
    const double aw = std::clamp(err / (w_max_ * dt_), -1.0, 1.0);
    const double au = 1.0;
    seq[2 * t] = static_cast<float>(au);
    seq[2 * t + 1] = static_cast<float>(aw);
    x += v * std::cos(psi) * dt_;
    y += v * std::sin(psi) * dt_;
    v = std::clamp(v + au * u_max_ * dt_, v_min_, v_max_);
    psi += static_cast<float>(aw) * w_max_ * dt_;
  }
}

void MpcPlanner::Perturb(const float* center, double scale, env::Rng* rng, float* seq) const {
  const double rho = mpc_.noise_correlation();
  const double innovation = std::sqrt(1.0 - rho * rho);
  const double su = scale * mpc_.accel_noise_std(), sw = scale * mpc_.turn_noise_std();
  double nu = rng->Normal(), nw = rng->Normal();
  for (int t = 0; t < horizon_; ++t) {
    if (t > 0) {
      nu = rho * nu + innovation * rng->Normal();
      nw = rho * nw + innovation * rng->Normal();
    }
    seq[2 * t] = static_cast<float>(std::clamp(center[2 * t] + su * nu, -1.0, 1.0));
    seq[2 * t + 1] = static_cast<float>(std::clamp(center[2 * t + 1] + sw * nw, -1.0, 1.0));
  }
}

double MpcPlanner::Rollout(const World& w, const float* seq) const {
  const double gamma = mpc_.discount();
  const double margin = mpc_.clearance_margin_m(), inv_margin = 1.0 / margin;
  const double w_clear = mpc_.clearance_weight();
  const double band = mpc_.edge_band_m(), w_edge = mpc_.edge_weight();
  const double pad0 = mpc_.threat_pad_m(), pad_rate = mpc_.threat_pad_growth_mps();
  const double goal_r = kGoalRadiusFraction * goal_radius_;
  const double w_goal = mpc_.goal_weight();
  const double wall_m = mpc_.wall_margin_m();
  const double sigma_pad = mpc_.threat_pad_sigmas();
  double x = w.x, y = w.y, v = w.v, psi = w.psi;
  double cost = 0.0, discount = 1.0;
  double tx[kMaxThreats], ty[kMaxThreats], tvx[kMaxThreats], tvy[kMaxThreats];
  for (int i = 0; i < w.num_threats; ++i) tx[i] = w.tx[i], ty[i] = w.ty[i], tvx[i] = w.tvx[i], tvy[i] = w.tvy[i];
  const double s_max = threat_speed_, a_max = threat_accel_;
  for (int t = 0; t < horizon_; ++t) {
    const double c = std::cos(psi), sn = std::sin(psi);
    // Threats decide on the UAV's state at the start of the step.
    for (int i = 0; i < w.num_threats; ++i) {
      if (w.tmodel[i] != kConstantVelocity) {
        double ax = x, ay = y;
        if (w.tmodel[i] == kIntercept) {
          const double lead = env::InterceptTime({x - tx[i], y - ty[i]}, {v * c, v * sn}, s_max, threat_lead_s_);
          ax += lead * v * c;
          ay += lead * v * sn;
        }
        double dx = ax - tx[i], dy = ay - ty[i];
        const double n = std::sqrt(dx * dx + dy * dy);
        double dvx = -tvx[i], dvy = -tvy[i];
        if (n > 0) dvx += s_max * dx / n, dvy += s_max * dy / n;
        double accx = dvx / dt_, accy = dvy / dt_;
        const double an = std::sqrt(accx * accx + accy * accy);
        if (an > a_max) accx *= a_max / an, accy *= a_max / an;
        tvx[i] += accx * dt_;
        tvy[i] += accy * dt_;
        const double vn = std::sqrt(tvx[i] * tvx[i] + tvy[i] * tvy[i]);
        if (vn > s_max) tvx[i] *= s_max / vn, tvy[i] *= s_max / vn;
      }
      tx[i] += tvx[i] * dt_;
      ty[i] += tvy[i] * dt_;
    }
    x += v * c * dt_;
    y += v * sn * dt_;
    v = std::clamp(v + static_cast<double>(seq[2 * t]) * u_max_ * dt_, v_min_, v_max_);
    psi += static_cast<double>(seq[2 * t + 1]) * w_max_ * dt_;
    const double tau = (t + 1) * dt_;
    discount *= gamma;
    const double gdx = x - w.gx, gdy = y - w.gy;
    const bool out = x < wall_m || x > arena_ - wall_m || y < wall_m || y > arena_ - wall_m;
    if (out) return cost + mpc_.collision_penalty() * discount + w_goal * std::sqrt(gdx * gdx + gdy * gdy);
    bool crash = false;
    double stage = 0.0;
    for (int i = 0; i < w.num_statics && !crash; ++i) {
      const double dx = x - w.sx[i], dy = y - w.sy[i];
      const double d2 = dx * dx + dy * dy;
      const double r = w.sr[i], rm = r + margin;
      if (d2 < r * r) {
        crash = true;
      } else if (d2 < rm * rm) {
        const double f = 1.0 - (std::sqrt(d2) - r) * inv_margin;
        stage += w_clear * f * f;
      }
    }
    const double pad = pad0 + pad_rate * tau;
    for (int i = 0; i < w.num_threats && !crash; ++i) {
      const double dx = x - tx[i], dy = y - ty[i];
      const double d2 = dx * dx + dy * dy;
      const double r = w.tr[i] + pad + sigma_pad * (w.tsp[i] + tau * w.tsv[i]), rm = r + margin;
      if (d2 < r * r) {
        crash = true;
      } else if (d2 < rm * rm) {
        const double f = 1.0 - (std::sqrt(d2) - r) * inv_margin;
        stage += w_clear * f * f;
      }
    }
    if (crash) return cost + mpc_.collision_penalty() * discount + w_goal * std::sqrt(gdx * gdx + gdy * gdy);
    const double edge = std::min(std::min(x, arena_ - x), std::min(y, arena_ - y));
    if (edge < band) {
      const double f = (band - edge) / band;
      stage += w_edge * f * f;
    }
    cost += discount * stage;
    if (gdx * gdx + gdy * gdy <= goal_r * goal_r) {
      // Reached: as if it went on towards the goal at full speed.
      return cost - w_goal * v_max_ * dt_ * (horizon_ - 1 - t);
    }
  }
  const double gdx = w.gx - x, gdy = w.gy - y;
  const double heading_error = std::fabs(env::WrapAngle(std::atan2(gdy, gdx) - psi));
  return cost + w_goal * std::sqrt(gdx * gdx + gdy * gdy) + mpc_.heading_weight() * heading_error;
}

void MpcPlanner::Plan(const World& w, CopyState* s, float* action) {
  const int h2 = 2 * horizon_;
  const int samples = mpc_.samples();
  float* seqs = seqs_.data();
  double best_cost = kInf;
  const float* center = s->has_warm ? s->warm.data() : nullptr;
  for (int it = 0; it < mpc_.iterations(); ++it) {
    int k = 0;
    if (it == 0) {
      if (s->has_warm && k < samples) std::copy_n(s->warm.data(), h2, seqs + h2 * k++);
      for (const double offset : kGoalOffsetsRad) {
        if (k >= samples) break;
        HeadingCandidate(w, offset, false, 0.0, 0.0, seqs + h2 * k);
        if (center == nullptr) center = seqs + h2 * k;  // "turn to the goal"
        ++k;
      }
      // Flee the nearest threat (by current distance).
      int nearest = -1;
      double nearest_d2 = kInf;
      for (int i = 0; i < w.num_threats; ++i) {
        const double d2 = (w.tx[i] - w.x) * (w.tx[i] - w.x) + (w.ty[i] - w.y) * (w.ty[i] - w.y);
        if (d2 < nearest_d2) nearest_d2 = d2, nearest = i;
      }
      if (nearest >= 0) {
        for (const double offset : kFleeOffsetsRad) {
          if (k >= samples) break;
          HeadingCandidate(w, offset, true, w.tx[nearest], w.ty[nearest], seqs + h2 * k++);
        }
      }
      for (const float au : kConstAccel) {
        for (const float aw : kConstTurn) {
          if (k >= samples) break;
          float* seq = seqs + h2 * k++;
          for (int t = 0; t < horizon_; ++t) seq[2 * t] = au, seq[2 * t + 1] = aw;
        }
      }
      if (center == nullptr) {  // samples too few for any structured candidate
        std::fill(best_.begin(), best_.end(), 0.0f);
        center = best_.data();
      }
      // Perturbations of the warm start (or of "turn to the goal").
      for (; k < samples; ++k) Perturb(center, 1.0, &s->rng, seqs + h2 * k);
    } else {
      const double scale = std::pow(mpc_.refine_std_scale(), it);
      for (; k < samples; ++k) Perturb(best_.data(), scale, &s->rng, seqs + h2 * k);
    }
    int best_k = -1;
    for (int j = 0; j < samples; ++j) {
      const double c = Rollout(w, seqs + h2 * j);
      if (c < best_cost) best_cost = c, best_k = j;
    }
    if (best_k < 0 && it == 0) best_k = 0;  // every cost NaN: keep the first candidate
    if (best_k >= 0) std::copy_n(seqs + h2 * best_k, h2, best_.data());
  }
  action[0] = best_[0];
  action[1] = best_[1];
  // Warm start of the next decision: shifted by one step, last step held.
  std::copy(best_.begin() + 2, best_.end(), s->warm.begin());
  s->warm[h2 - 2] = best_[h2 - 2];
  s->warm[h2 - 1] = best_[h2 - 1];
  s->has_warm = true;
}

}  // namespace dtd3::planners
