// ObservationPipeline: turns the environment's observations and sensor
// frames into the policy's states, for a batch of environment copies at once.
//
// Data path of one call (one actor or evaluator tick):
//   n rows, each (copy id, raw observation, the sensor frame it was built
//   from, "starts an episode" flag) -> per-copy state (filters, track
//   histories) advanced by one frame -> n policy states.
//
// Contract of Process:
//   - copies[j] are distinct ids >= 0 within one call, any subset of the
//     copies in any order; a copy is one environment stream whose frames
//     arrive one env step apart, in order.
//   - episode_start[j] != 0: row j is the first frame of a new episode of
//     copies[j]; whatever the copy carried before is forgotten first.
//     Otherwise row j is the frame one step after the copy's previous row
//     (that includes the frame that ended an episode: the caller feeds it as
//     an ordinary row, then the reset frame with episode_start set).
//   - obs row j holds obs_dim() values (env::ObservationDim); frames[j] is
//     the sensor frame obs row j was built from. A threat that was not
//     observed in a frame has no report in frames[j]->tracks (the sensor
//     model today reports every threat every step).
//   - writes n rows of state_dim() values to `states`.
// Pointers are borrowed for the call only. Implementations are not
// thread-safe (one per actor / evaluator thread) and, once every copy has
// been seen, must not allocate in Process.
#ifndef DTD3_COMMON_PERCEPTION_OBSERVATION_PIPELINE_H_
#define DTD3_COMMON_PERCEPTION_OBSERVATION_PIPELINE_H_

#include <algorithm>
#include <cstdint>

#include "common/env/track_estimate.h"
#include "common/env/types.h"

namespace dtd3::perception {

// One call's rows; every array has n entries (obs: n x obs_dim floats).
struct PipelineRows {
  int n = 0;
  const int* copies = nullptr;
  const float* obs = nullptr;
  const env::SensorFrame* const* frames = nullptr;
  const uint8_t* episode_start = nullptr;
};

class ObservationPipeline {
 public:
  virtual ~ObservationPipeline() = default;
  virtual int obs_dim() const = 0;
  virtual int state_dim() const = 0;
  // See the header comment; `states` is [rows.n, state_dim()].
  virtual void Process(const PipelineRows& rows, float* states) = 0;
  // What the pipeline believes about copy `copy`'s tracks after its latest
  // row: writes up to `capacity` entries to `out`, returns how many. 0 for a
  // pipeline that keeps no per-track state, or a copy never seen.
  virtual int TrackEstimates(int /*copy*/, env::TrackEstimate* /*out*/, int /*capacity*/) const { return 0; }
};

// The baselines' pipeline: the state is the raw observation (both
// perception switches off). Ignores the frames and the flags; stateless.
class IdentityPipeline : public ObservationPipeline {
 public:
  explicit IdentityPipeline(int obs_dim = env::kObsDim) : obs_dim_(obs_dim) {}
  int obs_dim() const override { return obs_dim_; }
  int state_dim() const override { return obs_dim_; }
  void Process(const PipelineRows& rows, float* states) override {
    std::copy_n(rows.obs, static_cast<size_t>(rows.n) * obs_dim_, states);
  }

 private:
  int obs_dim_;
};

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_OBSERVATION_PIPELINE_H_
