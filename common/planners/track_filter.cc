#include "common/planners/track_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/env/geometry.h"

namespace dtd3::planners {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;
constexpr double kMinVariance = 1e-4;  // (1 cm)^2: keeps exact sensors well-conditioned
constexpr double kMinProbability = 1e-6;
constexpr double kInf = std::numeric_limits<double>::infinity();

// log(exp(a) + exp(b)), safe for -inf arguments.
double LogAdd(double a, double b) {
  if (a < b) std::swap(a, b);
  if (b == -kInf) return a;
  return a + std::log1p(std::exp(b - a));
}

// Log density of a 2-D isotropic Gaussian of per-axis variance `var` at a
// displacement of squared length d2.
double LogNormal2(double d2, double var) { return -0.5 * d2 / var - std::log(kTwoPi * var); }

}  // namespace

TrackFilterParams TrackFilterParams::FromConfig(const config::EnvConfig& env, double accel_std_mps2) {
  TrackFilterParams p;
  const config::SensorConfig& s = env.sensor();
  p.dt_s = env.dt_s();
  if (s.noise() == config::SensorConfig::ON) {
    p.calm_std_m = s.calm_std_m();
    p.storm_std_m = s.storm_std_m();
    p.p_calm_to_storm = s.p_calm_to_storm();
    p.p_storm_to_calm = s.p_storm_to_calm();
    p.outlier_prob = s.outlier_prob();
    p.outlier_min_m = s.outlier_min_m();
    p.outlier_max_m = s.outlier_max_m();
  }
  p.accel_std_mps2 = accel_std_mps2;
  p.max_speed_mps = env.threat().max_speed_mps();
  p.max_accel_mps2 = env.threat().max_accel_mps2();
  p.max_lead_s = env.threat().intercept_max_lead_s();
  p.switch_prob = std::clamp(env.dt_s() / env.threat().mean_dwell_s(), 0.0, 0.5);
  // Inliers lie within about 4 storm stds of the prediction.
  p.gate_m = std::max(4.0, 4.0 * p.storm_std_m);
  return p;
}

TrackFilter::TrackFilter(const TrackFilterParams& params) : p_(params) { Reset(); }

void TrackFilter::Reset() {
  size_ = 0;
  first_frame_ = true;
  outliers_ = 0;
  const double total = p_.p_calm_to_storm + p_.p_storm_to_calm;
  p_storm_ = total > 0.0 ? p_.p_calm_to_storm / total : 0.0;
}

double TrackFilter::RegimeVariance() const {
  const double v = p_storm_ * p_.storm_std_m * p_.storm_std_m + (1.0 - p_storm_) * p_.calm_std_m * p_.calm_std_m;
  return std::max(v, kMinVariance);
}

void TrackFilter::StartTrack(Track* t, env::Vec2 pos, bool at_rest) const {
  t->pos = pos;
  t->vel = {};
  t->var_pp = RegimeVariance() + 0.25;
  t->var_pv = 0.0;
  t->var_vv = at_rest ? 0.01 : 0.5 * p_.max_speed_mps * p_.max_speed_mps;
  t->model_prob.fill(1.0 / kNumTrackModels);
  t->age = 0;
  t->outliers_in_row = 0;
}

void TrackFilter::Predict(const TrackContext& context) {
  const double dt = p_.dt_s;
  const double q = p_.accel_std_mps2 * p_.accel_std_mps2;
  const double s = p_.max_speed_mps;
  const double eps = p_.switch_prob;
  for (int i = 0; i < size_; ++i) {
    Track& t = tracks_[i];
    // Each model's prediction (velocity first, then position, as the threats move).
    env::Vec2 vel[kNumTrackModels];
    vel[kConstantVelocity] = t.vel;
    if (context.valid) {
      const env::Vec2 aim_pursuit = context.uav_pos;
      const double lead = env::InterceptTime(context.uav_pos - t.pos, context.uav_vel, s, p_.max_lead_s);
      const env::Vec2 aim_intercept = context.uav_pos + lead * context.uav_vel;
      const env::Vec2 aims[2] = {aim_pursuit, aim_intercept};
      for (int k = 0; k < 2; ++k) {
        const env::Vec2 acc =
            env::ClampLength((1.0 / dt) * (env::Towards(t.pos, aims[k], s) - t.vel), p_.max_accel_mps2);
        vel[kPursuit + k] = env::ClampLength(t.vel + dt * acc, s);
      }
    } else {
      vel[kPursuit] = vel[kIntercept] = t.vel;
    }
    double total = 0.0;
    for (int k = 0; k < kNumTrackModels; ++k) {
      t.model_prob[k] = (1.0 - eps) * t.model_prob[k] + eps / kNumTrackModels;
      total += t.model_prob[k];
    }
    env::Vec2 mean_vel;
    for (int k = 0; k < kNumTrackModels; ++k) {
      t.model_prob[k] /= total;
      mean_vel = mean_vel + t.model_prob[k] * vel[k];
    }
    double spread = 0.0;  // per-axis variance of the models' velocities
    for (int k = 0; k < kNumTrackModels; ++k) {
      model_pos_[i][k] = t.pos + dt * vel[k];
      const env::Vec2 d = vel[k] - mean_vel;
      spread += 0.5 * t.model_prob[k] * (d.x * d.x + d.y * d.y);
    }
    t.pos = t.pos + dt * mean_vel;
    t.vel = mean_vel;
    const double a = t.var_pp, b = t.var_pv, c = t.var_vv;
    t.var_pp = a + 2.0 * dt * b + dt * dt * c + 0.25 * q * dt * dt * dt * dt;
    t.var_pv = b + dt * c + 0.5 * q * dt * dt * dt;
    t.var_vv = c + q * dt * dt;
    model_var_[i] = t.var_pp;  // the variance of each model's own prediction
    t.var_pp += dt * dt * spread;
    t.var_pv += dt * spread;
    t.var_vv += spread;
  }
}

void TrackFilter::Update(const env::Vec2* reports, int m, const TrackContext& context) {
  m = std::clamp(m, 0, kMaxTracks);
  Predict(context);

  // Regime: one Markov transition.
  p_storm_ = p_storm_ * (1.0 - p_.p_storm_to_calm) + (1.0 - p_storm_) * p_.p_calm_to_storm;

  // Association: the permutation of least capped total squared distance.
  const int n = std::max(size_, m);
  const double gate2 = p_.gate_m * p_.gate_m;
  double d2[kMaxTracks][kMaxTracks];
  for (int i = 0; i < size_; ++i) {
    for (int j = 0; j < m; ++j) {
      const env::Vec2 r = reports[j] - tracks_[i].pos;
      d2[i][j] = r.x * r.x + r.y * r.y;
    }
  }
  int perm[kMaxTracks], best[kMaxTracks];
  for (int i = 0; i < n; ++i) perm[i] = best[i] = i;
  double best_cost = kInf;
  do {
    double cost = 0.0;
    for (int i = 0; i < n && cost < best_cost; ++i) {
      cost += (i < size_ && perm[i] < m) ? std::min(d2[i][perm[i]], gate2) : gate2;
    }
    if (cost < best_cost) {
      best_cost = cost;
      std::copy(perm, perm + n, best);
    }
  } while (std::next_permutation(perm, perm + n));

  // Regime belief from the assigned innovations.
  const double var_calm = std::max(p_.calm_std_m * p_.calm_std_m, kMinVariance);
  const double var_storm = std::max(p_.storm_std_m * p_.storm_std_m, kMinVariance);
  const double po = p_.outlier_prob;
  const double ring = std::max(p_.outlier_max_m - p_.outlier_min_m, 1.0);
  auto log_outlier = [&](double d2v) {
    if (po <= 0.0) return -kInf;
    const double r = std::max({std::sqrt(d2v), p_.outlier_min_m, 1.0});
    return std::log(po / (kTwoPi * r * ring));
  };
  const double log_inlier_weight = po < 1.0 ? std::log(1.0 - po) : -kInf;
  double log_odds = 0.0;
  for (int i = 0; i < size_; ++i) {
    if (best[i] >= m) continue;
    const double d = d2[i][best[i]];
    const double a = tracks_[i].var_pp;
    const double lo = log_outlier(d);
    const double ll_storm = LogAdd(log_inlier_weight + LogNormal2(d, a + var_storm), lo);
    const double ll_calm = LogAdd(log_inlier_weight + LogNormal2(d, a + var_calm), lo);
    log_odds += ll_storm - ll_calm;
  }
  if (p_.storm_std_m != p_.calm_std_m) {
    const double prior = std::clamp(p_storm_, kMinProbability, 1.0 - kMinProbability);
    const double lo = std::clamp(std::log(prior / (1.0 - prior)) + log_odds, -30.0, 30.0);
    p_storm_ = std::clamp(1.0 / (1.0 + std::exp(-lo)), kMinProbability, 1.0 - kMinProbability);
  }

  // Per-track outlier test and Kalman update.
  bool assigned[kMaxTracks] = {};
  int kept = 0;
  for (int i = 0; i < size_; ++i) {
    const int j = best[i];
    if (j >= m) continue;  // more tracks than reports: the unassigned ones end
    assigned[j] = true;
    Track t = tracks_[i];
    const double d = d2[i][j];
    const double a = t.var_pp;
    const double ls = std::log(p_storm_) + LogNormal2(d, a + var_storm);
    const double lc = std::log(1.0 - p_storm_) + LogNormal2(d, a + var_calm);
    const double l_inlier = log_inlier_weight + LogAdd(ls, lc);
    if (log_outlier(d) > l_inlier) {
      ++outliers_;
      if (++t.outliers_in_row >= kReinitAfterOutliers) StartTrack(&t, reports[j], false);
    } else {
      // Measurement variance: the regimes weighted by their responsibility.
      const double ws = 1.0 / (1.0 + std::exp(std::clamp(lc - ls, -50.0, 50.0)));
      const double r = ws * var_storm + (1.0 - ws) * var_calm;
      // Model probabilities from each model's own prediction.
      double log_w[kNumTrackModels], log_max = -kInf;
      for (int k = 0; k < kNumTrackModels; ++k) {
        const env::Vec2 e = reports[j] - model_pos_[i][k];
        log_w[k] =
            std::log(std::max(t.model_prob[k], kMinProbability)) + LogNormal2(e.x * e.x + e.y * e.y, model_var_[i] + r);
        log_max = std::max(log_max, log_w[k]);
      }
      double total = 0.0;
      for (int k = 0; k < kNumTrackModels; ++k) total += (t.model_prob[k] = std::exp(log_w[k] - log_max));
      for (int k = 0; k < kNumTrackModels; ++k) t.model_prob[k] /= total;
      const double s = a + r;
      const double kp = a / s, kv = t.var_pv / s;
      const env::Vec2 nu = reports[j] - t.pos;
      t.pos = t.pos + kp * nu;
      t.vel = t.vel + kv * nu;
      const double speed = env::Norm(t.vel);
      if (speed > p_.max_speed_mps) t.vel = (p_.max_speed_mps / speed) * t.vel;
      const double b = t.var_pv;
      t.var_pp = a * r / s;
      t.var_pv = b * r / s;
      t.var_vv = std::max(t.var_vv - b * b / s, 0.0);
      t.outliers_in_row = 0;
    }
    ++t.age;
    tracks_[kept++] = t;
  }
  size_ = kept;
  // More reports than tracks: new tracks.
  for (int j = 0; j < m && size_ < kMaxTracks; ++j) {
    if (!assigned[j]) StartTrack(&tracks_[size_++], reports[j], first_frame_);
  }
  first_frame_ = false;
}

}  // namespace dtd3::planners
