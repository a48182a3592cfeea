// ObservationPipeline: turns the environment's observations into the
// policy's state, per environment copy. The baselines use the identity
// (raw 29 values); Dynamic-TD3 plugs in PAG-KF + ATREM fusion here (44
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
  // obs: kObsDim values of copy `env_index`; writes state_dim() values.
  virtual void Process(int env_index, const float* obs, float* state) = 0;
};

class IdentityPipeline : public ObservationPipeline {
 public:
  int state_dim() const override { return env::kObsDim; }
  void Reset(int) override {}
  void Process(int, const float* obs, float* state) override { std::copy_n(obs, env::kObsDim, state); }
};

}  // namespace dtd3::actor

#endif  // DTD3_ACTOR_OBSERVATION_PIPELINE_H_
