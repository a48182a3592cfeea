// VecEnvPipelineDriver: steps a VecEnv and feeds an ObservationPipeline the
// way the rollout worker does: every copy each tick (an ended episode's row
// carries its final observation and frame), then the restarted copies as
// episode starts. Every buffer is allocated at construction, so a caller can
// time the pipeline or count its allocations alone. For benchmarks and tests
// that exercise a pipeline without a worker; `vec` and `pipeline` are
// borrowed and must outlive the driver. Not thread-safe.
#ifndef DTD3_COMMON_PERCEPTION_VEC_ENV_PIPELINE_DRIVER_H_
#define DTD3_COMMON_PERCEPTION_VEC_ENV_PIPELINE_DRIVER_H_

#include <algorithm>
#include <cstdint>
#include <vector>

#include "common/env/vec_env.h"
#include "common/perception/observation_pipeline.h"

namespace dtd3::perception {

class VecEnvPipelineDriver {
 public:
  VecEnvPipelineDriver(env::VecEnv* vec, ObservationPipeline* pipeline)
      : vec_(vec), pipeline_(pipeline), k_(vec->size()), od_(vec->obs_dim()), sd_(pipeline->state_dim()) {
    obs_.resize(k_ * od_);
    final_obs_.resize(k_ * od_);
    rows_obs_.resize(k_ * od_);
    restart_obs_.resize(k_ * od_);
    states_.resize(k_ * sd_);
    restart_states_.resize(k_ * sd_);
    results_.resize(k_);
    final_frames_.resize(k_);
    frames_.resize(k_);
    restart_frames_.resize(k_);
    restart_copies_.resize(k_);
    copies_.resize(k_);
    for (int i = 0; i < k_; ++i) copies_[i] = i;
    zeros_.assign(k_, 0);
    ones_.assign(k_, 1);
  }

  // Resets every copy and feeds its first frame as an episode start.
  void Reset() {
    vec_->Reset(obs_.data());
    for (int i = 0; i < k_; ++i) frames_[i] = &vec_->env(i).sensor();
    pipeline_->Process({k_, copies_.data(), obs_.data(), frames_.data(), ones_.data()}, states_.data());
  }

  // Steps every copy with `actions` ([K, kActDim]) and prepares the rows of
  // the next Process.
  void Step(const float* actions) {
    vec_->Step(actions, obs_.data(), final_obs_.data(), results_.data(), nullptr, final_frames_.data());
    restarts_ = 0;
    for (int i = 0; i < k_; ++i) {
      const bool done = results_[i].terminated || results_[i].truncated;
      std::copy_n((done ? final_obs_ : obs_).data() + i * od_, od_, rows_obs_.data() + i * od_);
      frames_[i] = done ? &final_frames_[i] : &vec_->env(i).sensor();
      if (!done) continue;
      restart_copies_[restarts_] = i;
      restart_frames_[restarts_] = &vec_->env(i).sensor();
      std::copy_n(obs_.data() + i * od_, od_, restart_obs_.data() + restarts_ * od_);
      ++restarts_;
    }
  }

  // Feeds the pipeline the last Step's rows (one call, plus one for the
  // restarted copies); returns how many copies restarted.
  int Process() {
    pipeline_->Process({k_, copies_.data(), rows_obs_.data(), frames_.data(), zeros_.data()}, states_.data());
    if (restarts_ > 0) {
      pipeline_->Process({restarts_, restart_copies_.data(), restart_obs_.data(), restart_frames_.data(), ones_.data()},
                         restart_states_.data());
    }
    return restarts_;
  }

  // The states of the last Process's first call, [K, state_dim].
  const std::vector<float>& states() const { return states_; }

 private:
  env::VecEnv* vec_;
  ObservationPipeline* pipeline_;
  const int k_, od_, sd_;
  int restarts_ = 0;
  std::vector<float> obs_, final_obs_, rows_obs_, restart_obs_, states_, restart_states_;
  std::vector<env::StepResult> results_;
  std::vector<env::SensorFrame> final_frames_;
  std::vector<const env::SensorFrame*> frames_, restart_frames_;
  std::vector<int> copies_, restart_copies_;
  std::vector<uint8_t> zeros_, ones_;
};

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_VEC_ENV_PIPELINE_DRIVER_H_
