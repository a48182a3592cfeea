// ObservationPipeline: turns the environment's observations into the
// policy's state, per environment copy. The baselines use the identity
// (the raw observation: env::ObservationDim values, 29 to 72 by
// env.observation); Dynamic-TD3 plugs in PAG-KF + ATREM fusion here (15 more
// values) without the rollout worker changing.
#ifndef DTD3_ACTOR_OBSERVATION_PIPELINE_H_
#define DTD3_ACTOR_OBSERVATION_PIPELINE_H_

#include <algorithm>

#include "common/env/types.h"

namespace dtd3::actor {

class ObservationPipeline {
 public:
  virtual ~ObservationPipeline() = default;
  virtual int state_dim() const = 0;
  // Copy `env_index` started a new episode.
  virtual void Reset(int env_index) = 0;
  // obs: env::ObservationDim values of copy `env_index`; writes state_dim() values.
  virtual void Process(int env_index, const float* obs, float* state) = 0;
};

class IdentityPipeline : public ObservationPipeline {
 public:
  explicit IdentityPipeline(int obs_dim = env::kObsDim) : obs_dim_(obs_dim) {}
  int state_dim() const override { return obs_dim_; }
  void Reset(int) override {}
  void Process(int, const float* obs, float* state) override { std::copy_n(obs, obs_dim_, state); }

 private:
  int obs_dim_;
};

}  // namespace dtd3::actor

#endif  // DTD3_ACTOR_OBSERVATION_PIPELINE_H_
