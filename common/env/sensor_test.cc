#include "common/env/sensor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/env/env_test_util.h"
#include "common/env/geometry.h"
#include "common/env/uav_env.h"

namespace dtd3::env {
namespace {

struct World {
  UavState uav;
  std::vector<StaticObstacle> statics;
  std::vector<Threat> threats;
};

World MakeWorld() {
  World w;
  w.uav.pos = {40.0, 60.0};
  w.uav.speed_mps = 2.0;
  w.uav.heading_rad = 0.7;
  w.statics = {{{20.0, 20.0}, 5.0}, {{70.0, 30.0}, 6.0}, {{50.0, 80.0}, 4.0}};
  for (int i = 0; i < 5; ++i) {
    w.threats.push_back(testing::MakeThreat(i, {10.0 + 15.0 * i, 50.0 - 5.0 * i}, Intent::kPursuit));
  }
  return w;
}

struct Moments {
  double sum = 0.0, sum2 = 0.0;
  long n = 0;
  void Add(double x) {
    sum += x;
    sum2 += x * x;
    ++n;
  }
  double Mean() const { return sum / n; }
  double Std() const { return std::sqrt(sum2 / n - Mean() * Mean()); }
};

// Track position errors over `frames` frames with the regime evolving.
Moments TrackErrors(const config::EnvConfig& config, int frames, int* storm_frames) {
  const SensorParams params = SensorParams::FromConfig(config);
  const World w = MakeWorld();
  Rng rng(2024);
  SensorFrame frame;
  frame.storm = InitialStorm(params, &rng);
  Moments m;
  *storm_frames = 0;
  for (int f = 0; f < frames; ++f) {
    frame.storm = NextStorm(params, frame.storm, &rng);
    SampleSensorFrame(params, w.uav, w.statics, w.threats, &rng, &frame);
    *storm_frames += frame.storm;
    for (size_t i = 0; i < w.threats.size(); ++i) {
      EXPECT_EQ(frame.tracks[i].track_id, w.threats[i].track_id);
      if (frame.tracks[i].outlier) continue;
      m.Add(frame.tracks[i].pos.x - w.threats[i].pos.x);
      m.Add(frame.tracks[i].pos.y - w.threats[i].pos.y);
    }
  }
  return m;
}

TEST(SensorTest, CalmRegimeNoiseStd) {
  config::EnvConfig config;
  config.mutable_sensor()->set_p_calm_to_storm(0.0);  // always calm
  config.mutable_sensor()->set_outlier_prob(0.0);
  int storm = 0;
  const Moments m = TrackErrors(config, 20000, &storm);
  EXPECT_EQ(storm, 0);
  EXPECT_NEAR(m.Std(), 0.3, 0.3 * 0.02);  // std error of the std ~0.2%
  EXPECT_NEAR(m.Mean(), 0.0, 0.005);
}

TEST(SensorTest, StormRegimeNoiseStd) {
  config::EnvConfig config;
  config.mutable_sensor()->set_p_calm_to_storm(1.0);  // always storm
  config.mutable_sensor()->set_p_storm_to_calm(0.0);
  config.mutable_sensor()->set_outlier_prob(0.0);
  int storm = 0;
  const Moments m = TrackErrors(config, 20000, &storm);
  EXPECT_EQ(storm, 20000);
  EXPECT_NEAR(m.Std(), 2.0, 2.0 * 0.02);
  EXPECT_NEAR(m.Mean(), 0.0, 0.03);
}

TEST(SensorTest, RegimeFollowsTheMarkovChain) {
  const config::EnvConfig config;  // p_cs 0.02, p_sc 0.05
  const SensorParams params = SensorParams::FromConfig(config);
  Rng rng(5);
  bool storm = InitialStorm(params, &rng);
  const int steps = 400000;
  int storm_steps = 0, storm_spells = 0;
  for (int i = 0; i < steps; ++i) {
    const bool next = NextStorm(params, storm, &rng);
    storm_spells += next && !storm;
    storm = next;
    storm_steps += storm;
  }
  // Stationary storm share p_cs / (p_cs + p_sc) = 2/7; mean storm spell 20.
  EXPECT_NEAR(static_cast<double>(storm_steps) / steps, 2.0 / 7.0, 0.015);
  EXPECT_NEAR(static_cast<double>(storm_steps) / storm_spells, 20.0, 1.0);
}

TEST(SensorTest, OutlierRateAndDistance) {
  const config::EnvConfig config;  // outlier_prob 0.03, 5..15 m
  const SensorParams params = SensorParams::FromConfig(config);
  const World w = MakeWorld();
  Rng rng(99);
  SensorFrame frame;
  const int frames = 40000;
  int outliers = 0;
  Moments dist;
  Vec2 dir_sum;
  for (int f = 0; f < frames; ++f) {
    SampleSensorFrame(params, w.uav, w.statics, w.threats, &rng, &frame);
    for (size_t i = 0; i < w.threats.size(); ++i) {
      if (!frame.tracks[i].outlier) continue;
      ++outliers;
      const Vec2 d = frame.tracks[i].pos - w.threats[i].pos;
      const double r = Length(d);
      EXPECT_GE(r, 5.0 - 1e-9);
      EXPECT_LE(r, 15.0 + 1e-9);
      dist.Add(r);
      dir_sum = dir_sum + (1.0 / r) * d;
    }
  }
  const double n = frames * 5.0;
  // Binomial std of the rate: sqrt(0.03 * 0.97 / 2e5) = 3.8e-4.
  EXPECT_NEAR(outliers / n, 0.03, 0.0016);
  EXPECT_NEAR(dist.Mean(), 10.0, 0.15);         // uniform 5..15: std 2.9 / sqrt(6000)
  EXPECT_LT(Length(dir_sum) / outliers, 0.05);  // no preferred direction
}

TEST(SensorTest, StaticAndSelfNoise) {
  const config::EnvConfig config;
  const SensorParams params = SensorParams::FromConfig(config);
  const World w = MakeWorld();
  Rng rng(7);
  SensorFrame frame;
  Moments stat, self_pos, self_vel;
  const Vec2 vel{2.0 * std::cos(0.7), 2.0 * std::sin(0.7)};
  for (int f = 0; f < 20000; ++f) {
    SampleSensorFrame(params, w.uav, w.statics, w.threats, &rng, &frame);
    for (size_t i = 0; i < w.statics.size(); ++i) {
      stat.Add(frame.static_pos[i].x - w.statics[i].pos.x);
      stat.Add(frame.static_pos[i].y - w.statics[i].pos.y);
    }
    self_pos.Add(frame.uav_pos.x - w.uav.pos.x);
    self_pos.Add(frame.uav_pos.y - w.uav.pos.y);
    self_vel.Add(frame.uav_vel.x - vel.x);
    self_vel.Add(frame.uav_vel.y - vel.y);
  }
  EXPECT_NEAR(stat.Std(), 0.1, 0.002);
  EXPECT_NEAR(self_pos.Std(), 0.1, 0.002);
  EXPECT_NEAR(self_vel.Std(), 0.05, 0.001);
}

TEST(SensorTest, NoiseOffIsExact) {
  config::EnvConfig config;
  config.mutable_sensor()->set_noise(config::SensorConfig::OFF);
  config.mutable_sensor()->set_outlier_prob(1.0);
  config.mutable_sensor()->set_p_calm_to_storm(1.0);
  const SensorParams params = SensorParams::FromConfig(config);
  const World w = MakeWorld();
  Rng rng(1);
  SensorFrame frame;
  frame.storm = InitialStorm(params, &rng);
  for (int f = 0; f < 100; ++f) {
    frame.storm = NextStorm(params, frame.storm, &rng);
    SampleSensorFrame(params, w.uav, w.statics, w.threats, &rng, &frame);
    EXPECT_FALSE(frame.storm);
    EXPECT_EQ(frame.uav_pos.x, w.uav.pos.x);
    EXPECT_EQ(frame.uav_pos.y, w.uav.pos.y);
    EXPECT_EQ(frame.uav_vel.x, 2.0 * std::cos(0.7));
    for (size_t i = 0; i < w.statics.size(); ++i) {
      EXPECT_EQ(frame.static_pos[i].x, w.statics[i].pos.x);
      EXPECT_EQ(frame.static_pos[i].y, w.statics[i].pos.y);
    }
    for (size_t i = 0; i < w.threats.size(); ++i) {
      EXPECT_FALSE(frame.tracks[i].outlier);
      EXPECT_EQ(frame.tracks[i].pos.x, w.threats[i].pos.x);
      EXPECT_EQ(frame.tracks[i].pos.y, w.threats[i].pos.y);
    }
  }
}

// The environment really feeds noisy frames: reported threat positions
// deviate from the truth by about the calm/storm mixture.
TEST(SensorTest, EnvironmentReportsNoisyTracks) {
  config::EnvConfig config;
  config.mutable_sensor()->set_p_calm_to_storm(0.0);
  config.mutable_sensor()->set_outlier_prob(0.0);
  config.mutable_threat()->set_mean_dwell_s(1e12);
  UavEnv env(config);
  float obs[kMaxObsDim];
  Moments m;
  const float hover[2] = {-1, 0};
  for (uint64_t seed = 0; seed < 50; ++seed) {
    env.Reset(seed, obs);
    for (int s = 0; s < 40 && !env.done(); ++s) {
      env.Step(hover, obs);
      for (size_t i = 0; i < env.threats().size(); ++i) {
        m.Add(env.sensor().tracks[i].pos.x - env.threats()[i].pos.x);
      }
    }
  }
  EXPECT_GT(m.n, 5000);
  EXPECT_NEAR(m.Std(), 0.3, 0.3 * 0.05);
}

}  // namespace
}  // namespace dtd3::env
