// Threat tracks from the simulator's own threat and sensor models, for the
// perception tests (not part of dtd3_perception).
//
// RecordEpisodes flies a UavEnv (s3d5 preset unless told otherwise) with a
// goal-seeking UAV, and keeps every step's ground-truth threats, the UAV's
// state and the sensor frame the environment produced. Reports for scripted
// noise (a forced calm-to-storm switch, outlier bursts) are drawn afterwards
// with env::SampleSensorFrame from the recorded ground truth.
#ifndef DTD3_COMMON_PERCEPTION_PERCEPTION_TEST_UTIL_H_
#define DTD3_COMMON_PERCEPTION_PERCEPTION_TEST_UTIL_H_

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/env/geometry.h"
#include "common/env/rng.h"
#include "common/env/sensor.h"
#include "common/env/uav_env.h"
#include "common/env/vec_env.h"
#include "common/perception/observation_pipeline.h"
#include "common/perception/vec_env_pipeline_driver.h"

namespace dtd3::perception::testing {

struct RecordedStep {
  env::UavState uav;
  std::vector<env::Threat> threats;  // ground truth after the step
  env::SensorFrame frame;            // what the sensor reported of it
};

struct RecordedEpisode {
  env::Vec2 goal;
  std::vector<env::StaticObstacle> statics;
  std::vector<RecordedStep> steps;  // steps[0] is the frame of Reset
};

inline config::Config S3d5Config(const std::vector<std::string>& overrides = {}) {
  return config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/s3d5.textproto", overrides);
}

// `episodes` episodes from seeds first_seed, first_seed + 1, ...; the UAV
// steers at the goal at full thrust with a slow weave (so its path bends and
// the hunting threats turn), until the episode ends.
inline std::vector<RecordedEpisode> RecordEpisodes(const config::EnvConfig& config, int episodes, uint64_t first_seed) {
  std::vector<RecordedEpisode> out(episodes);
  env::UavEnv env(config);
  std::vector<float> obs(env::kMaxObsDim);
  for (int e = 0; e < episodes; ++e) {
    env.Reset(first_seed + e, obs.data());
    RecordedEpisode& ep = out[e];
    ep.goal = env.goal();
    ep.statics = env.static_obstacles();
    auto record = [&] { ep.steps.push_back({env.uav(), env.threats(), env.sensor()}); };
    record();
    while (!env.done()) {
      const env::UavState& u = env.uav();
      const env::Vec2 to_goal = env.goal() - u.pos;
      const double weave = 0.6 * std::sin(0.15 * env.step_count());
      const double err = env::WrapAngle(std::atan2(to_goal.y, to_goal.x) + weave - u.heading_rad);
      const float action[2] = {1.0f, static_cast<float>(std::clamp(2.0 * err, -1.0, 1.0))};
      env.Step(action, obs.data());
      record();
    }
  }
  return out;
}

// Sensor reports of `episode`'s ground truth drawn with the sensor model
// `params_at(t)` and the regime `storm_at(t)` of step t; `rng` draws the noise.
template <typename ParamsAt, typename StormAt>
std::vector<env::SensorFrame> Resample(const RecordedEpisode& episode, ParamsAt params_at, StormAt storm_at,
                                       env::Rng* rng) {
  std::vector<env::SensorFrame> frames(episode.steps.size());
  for (size_t t = 0; t < episode.steps.size(); ++t) {
    const int step = static_cast<int>(t);
    frames[t].storm = storm_at(step);
    env::SampleSensorFrame(params_at(step), episode.steps[t].uav, episode.statics, episode.steps[t].threats, rng,
                           &frames[t]);
  }
  return frames;
}

inline double SquaredError(env::Vec2 a, env::Vec2 b) {
  const env::Vec2 d = a - b;
  return d.x * d.x + d.y * d.y;
}

// What DriveAsTheRolloutWorker saw.
struct DriveResult {
  long allocations = 0;  // from tick kWarmUpTicks on
  int restarts = 0;      // episodes that ended and restarted
  double sink = 0.0;     // sum of every tick's last state value (keeps the work observable)
};

// Drives `pipeline` over `vec` for `ticks` ticks as the rollout worker does
// (VecEnvPipelineDriver: every copy, final frames, then restarts), with
// weaving actions, and counts what `allocations()` (an allocation counter)
// grows by after the first kWarmUpTicks ticks.
inline constexpr int kWarmUpTicks = 200;
template <class AllocationCount>
DriveResult DriveAsTheRolloutWorker(env::VecEnv* vec, ObservationPipeline* pipeline, int ticks,
                                    AllocationCount allocations) {
  const int k = vec->size();
  const int sd = pipeline->state_dim();
  VecEnvPipelineDriver driver(vec, pipeline);
  std::vector<float> actions(k * env::kActDim, 0.6f);
  driver.Reset();
  DriveResult r;
  long before = 0;
  for (int step = 0; step < ticks; ++step) {
    if (step == kWarmUpTicks) before = allocations();
    for (int i = 0; i < k; ++i) actions[2 * i + 1] = static_cast<float>(std::sin(0.1 * step + i));
    driver.Step(actions.data());
    r.restarts += driver.Process();
    r.sink += driver.states()[sd - 1];
  }
  r.allocations = allocations() - before;
  return r;
}

}  // namespace dtd3::perception::testing

#endif  // DTD3_COMMON_PERCEPTION_PERCEPTION_TEST_UTIL_H_
