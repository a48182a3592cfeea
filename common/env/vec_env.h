// VecEnv: K UavEnv copies stepped together, with auto-reset, so a policy can
// run one batched forward pass per tick over all copies.
//
// Layout: observations are [K, obs_dim()] row-major (obs_dim() =
// ObservationDim(config), 29 for the paper's layout), actions [K, kActDim].
// When copy i ends, its result carries terminated/truncated and its final
// metrics are returned through `finished_metrics`; the observation written
// for i is already the first one of its next episode, and the final
// observation of the finished episode is written to `final_obs` (row i) for
// bootstrapping; its final sensor frame (the one that observation was built
// from) goes to `final_frames[i]` when the caller asks for it.
//
// Seeds: episode e (0, 1, ...) of copy i is UavEnv::Reset(MixSeed(seed, i, e)),
// so the whole vector is reproducible from one seed and any copy's episode
// can be replayed alone. Reset() restarts every copy at episode 0.
// Reset must come before the first Step. Not thread-safe. No allocation per
// Step. O(K) per Step.
#ifndef DTD3_COMMON_ENV_VEC_ENV_H_
#define DTD3_COMMON_ENV_VEC_ENV_H_

#include <cstdint>
#include <vector>

#include "common/env/uav_env.h"

namespace dtd3::env {

class VecEnv {
 public:
  VecEnv(const config::EnvConfig& config, int num_envs, uint64_t seed);

  int size() const { return static_cast<int>(envs_.size()); }
  int obs_dim() const { return envs_[0].obs_dim(); }
  // Resets every copy to its episode 0; writes [K, obs_dim()].
  void Reset(float* obs);
  // Steps every copy. `results` has K entries. For finished copies,
  // `final_obs` row i holds the last observation of the ended episode and
  // `finished_metrics[i]` its metrics, and `final_frames[i]` (K entries)
  // the sensor frame of that final observation (other rows untouched).
  // `final_obs`, `finished_metrics` and `final_frames` may be null when the
  // caller does not need them. A final frame is copied into the caller's
  // SensorFrame, whose vectors keep their capacity: no allocation once each
  // entry has held a frame with the most obstacles.
  // After Step, env(i).sensor() is the frame of row i of `obs` (for a
  // finished copy: the first frame of its next episode).
  void Step(const float* actions, float* obs, float* final_obs, StepResult* results, EpisodeMetrics* finished_metrics,
            SensorFrame* final_frames = nullptr);
  // Starts copy i's next episode from `episode_seed` itself (not from the
  // MixSeed rule), e.g. to replay episode e of an evaluation, whose seed is
  // MixSeed(eval seed, e) (common/eval/evaluator.h); writes its first
  // observation to `obs_row` (obs_dim() floats). Its later automatic resets
  // go on with the rule from its episode index, which this counts as an
  // episode. O(1) but for the reset itself.
  void ResetCopy(int i, uint64_t episode_seed, float* obs_row);
  // The seed of the MixSeed rule from now on (Reset restarts from episode 0).
  void set_seed(uint64_t seed) { seed_ = seed; }
  const UavEnv& env(int i) const { return envs_[i]; }
  // UavEnv::set_threat_presence on every copy (takes effect at each copy's next reset).
  void set_threat_presence(double p) {
    for (UavEnv& e : envs_) e.set_threat_presence(p);
  }
  // UavEnv::set_obstacle_counts on copy i (takes effect at its next reset).
  void set_obstacle_counts(int i, int statics, int threats) { envs_[i].set_obstacle_counts(statics, threats); }
  // Episodes started so far by copy i, minus one (the current episode index).
  uint64_t episode_index(int i) const { return episode_index_[i]; }

 private:
  std::vector<UavEnv> envs_;
  std::vector<uint64_t> episode_index_;
  uint64_t seed_;
};

// Deterministic seed mixing (splitmix64) used by VecEnv and evaluation:
// well-spread, distinct for distinct inputs with overwhelming probability.
uint64_t MixSeed(uint64_t a, uint64_t b);
// MixSeed(MixSeed(a, b), c).
uint64_t MixSeed(uint64_t a, uint64_t b, uint64_t c);

}  // namespace dtd3::env

#endif  // DTD3_COMMON_ENV_VEC_ENV_H_
