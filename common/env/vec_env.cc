#include "common/env/vec_env.h"

#include <algorithm>

#include "common/env/rng.h"
#include "common/util/check.h"

namespace dtd3::env {

namespace {

// Copy-assignment of each vector reuses the destination's capacity.
void CopyFrame(const SensorFrame& from, SensorFrame* to) {
  to->uav_pos = from.uav_pos;
  to->uav_vel = from.uav_vel;
  to->uav_heading_rad = from.uav_heading_rad;
  to->static_pos.assign(from.static_pos.begin(), from.static_pos.end());
  to->static_radius_m.assign(from.static_radius_m.begin(), from.static_radius_m.end());
  to->tracks.assign(from.tracks.begin(), from.tracks.end());
  to->storm = from.storm;
}

}  // namespace

uint64_t MixSeed(uint64_t a, uint64_t b) {
  return Mix64(Mix64(a ^ 0x6A09E667F3BCC908ULL) + 0x9E3779B97F4A7C15ULL * (b + 1));
}

uint64_t MixSeed(uint64_t a, uint64_t b, uint64_t c) { return MixSeed(MixSeed(a, b), c); }

VecEnv::VecEnv(const config::EnvConfig& config, int num_envs, uint64_t seed)
    : episode_index_(num_envs, 0), seed_(seed) {
  DTD3_CHECK(num_envs > 0) << "VecEnv needs at least one copy";
  envs_.reserve(num_envs);
  for (int i = 0; i < num_envs; ++i) envs_.emplace_back(config);
}

void VecEnv::Reset(float* obs) {
  for (int i = 0; i < size(); ++i) {
    episode_index_[i] = 0;
    envs_[i].Reset(MixSeed(seed_, i, 0), obs + i * obs_dim());
  }
}

void VecEnv::ResetCopy(int i, uint64_t episode_seed, float* obs_row) {
  DTD3_CHECK(i >= 0 && i < size()) << "copy " << i << " of " << size();
  ++episode_index_[i];
  envs_[i].Reset(episode_seed, obs_row);
}

void VecEnv::Step(const float* actions, float* obs, float* final_obs, StepResult* results,
                  EpisodeMetrics* finished_metrics, SensorFrame* final_frames) {
  for (int i = 0; i < size(); ++i) {
    const int d = obs_dim();
    float* row = obs + i * d;
    results[i] = envs_[i].Step(actions + i * kActDim, row);
    if (!envs_[i].done()) continue;
    if (final_obs != nullptr) std::copy(row, row + d, final_obs + i * d);
    if (finished_metrics != nullptr) finished_metrics[i] = envs_[i].metrics();
    if (final_frames != nullptr) CopyFrame(envs_[i].sensor(), &final_frames[i]);
    envs_[i].Reset(MixSeed(seed_, i, ++episode_index_[i]), row);
  }
}

}  // namespace dtd3::env
