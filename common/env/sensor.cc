#include "common/env/sensor.h"

#include <cmath>

#include "common/env/geometry.h"

namespace dtd3::env {
namespace {

Vec2 Noisy(Vec2 v, double std_dev, Rng* rng) {
  const double nx = rng->Normal();
  const double ny = rng->Normal();
  return {v.x + std_dev * nx, v.y + std_dev * ny};
}

}  // namespace

SensorParams SensorParams::FromConfig(const config::EnvConfig& config) {
  const config::SensorConfig& s = config.sensor();
  SensorParams p;
  p.noise_on = s.noise() == config::SensorConfig::ON;
  p.calm_std_m = s.calm_std_m();
  p.storm_std_m = s.storm_std_m();
  p.p_calm_to_storm = s.p_calm_to_storm();
  p.p_storm_to_calm = s.p_storm_to_calm();
  p.outlier_prob = s.outlier_prob();
  p.outlier_min_m = s.outlier_min_m();
  p.outlier_max_m = s.outlier_max_m();
  p.static_std_m = s.static_std_m();
  p.self_pos_std_m = s.self_pos_std_m();
  p.self_vel_std_mps = s.self_vel_std_mps();
  return p;
}

bool InitialStorm(const SensorParams& params, Rng* rng) {
  if (!params.noise_on) return false;
  const double total = params.p_calm_to_storm + params.p_storm_to_calm;
  if (total <= 0.0) return false;
  return rng->Uniform() < params.p_calm_to_storm / total;
}

bool NextStorm(const SensorParams& params, bool storm, Rng* rng) {
  if (!params.noise_on) return false;
  const double p_switch = storm ? params.p_storm_to_calm : params.p_calm_to_storm;
  return rng->Uniform() < p_switch ? !storm : storm;
}

void SampleSensorFrame(const SensorParams& params, const UavState& uav, const std::vector<StaticObstacle>& statics,
                       const std::vector<Threat>& threats, Rng* rng, SensorFrame* frame) {
  frame->static_pos.resize(statics.size());
  frame->static_radius_m.resize(statics.size());
  for (size_t i = 0; i < statics.size(); ++i) frame->static_radius_m[i] = statics[i].radius_m;
  frame->uav_heading_rad = uav.heading_rad;
  frame->tracks.resize(threats.size());
  const Vec2 vel{uav.speed_mps * std::cos(uav.heading_rad), uav.speed_mps * std::sin(uav.heading_rad)};
  if (!params.noise_on) {
    frame->storm = false;
    frame->uav_pos = uav.pos;
    frame->uav_vel = vel;
    for (size_t i = 0; i < statics.size(); ++i) frame->static_pos[i] = statics[i].pos;
    for (size_t i = 0; i < threats.size(); ++i) {
      frame->tracks[i] = {threats[i].track_id, threats[i].pos, false};
    }
    return;
  }
  frame->uav_pos = Noisy(uav.pos, params.self_pos_std_m, rng);
  frame->uav_vel = Noisy(vel, params.self_vel_std_mps, rng);
  for (size_t i = 0; i < statics.size(); ++i) {
    frame->static_pos[i] = Noisy(statics[i].pos, params.static_std_m, rng);
  }
  const double std_dev = frame->storm ? params.storm_std_m : params.calm_std_m;
  for (size_t i = 0; i < threats.size(); ++i) {
    TrackReport& report = frame->tracks[i];
    report.track_id = threats[i].track_id;
    if (rng->Uniform() < params.outlier_prob) {
      const double r = rng->Uniform(params.outlier_min_m, params.outlier_max_m);
      const double angle = rng->Uniform(-kPi, kPi);
      report.pos = {threats[i].pos.x + r * std::cos(angle), threats[i].pos.y + r * std::sin(angle)};
      report.outlier = true;
    } else {
      report.pos = Noisy(threats[i].pos, std_dev, rng);
      report.outlier = false;
    }
  }
}

}  // namespace dtd3::env
