// PipelinePolicy: a BatchPolicy on raw observations that runs an
// ObservationPipeline in front of another policy, so evaluation feeds a
// policy trained with the perception front end the same states the actors
// fed it (docs/PERCEPTION.md).
//
// Data path of one ActCopies call (n rows):
//   raw observations + the frames from ObserveSensorFrames + the episode
//   starts announced by BeginEpisode -> ObservationPipeline::Process (one
//   call) -> n states -> inner->ActCopies (one call).
// The caller must call BeginEpisode(copy) before a copy's first row (it
// starts the copy's tracks) and ObserveSensorFrames before every act call;
// a missing frame set or a size mismatch is a check failure (a bug of the
// caller in this process). Ground truth is not forwarded: the inner policy
// sees only what the pipeline makes of the sensor.
//
// Owns the pipeline, borrows `inner` (must outlive this). Not thread-safe.
// No allocation per call once the largest batch and every copy have been
// seen.
#ifndef DTD3_COMMON_PERCEPTION_PIPELINE_POLICY_H_
#define DTD3_COMMON_PERCEPTION_PIPELINE_POLICY_H_

#include <cstdint>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "common/perception/observation_pipeline.h"
#include "common/policy/batch_policy.h"
#include "common/util/check.h"

namespace dtd3::perception {

class PipelinePolicy : public policy::BatchPolicy {
 public:
  // inner->obs_dim() must be pipeline->state_dim() (a DTD3_CHECK).
  PipelinePolicy(std::unique_ptr<ObservationPipeline> pipeline, policy::BatchPolicy* inner)
      : pipeline_(std::move(pipeline)), inner_(inner) {
    DTD3_CHECK(inner_->obs_dim() == pipeline_->state_dim())
        << "policy " + inner_->name() + " takes " + std::to_string(inner_->obs_dim()) +
               " inputs but the perception pipeline gives states of " + std::to_string(pipeline_->state_dim());
  }

  std::string name() const override { return inner_->name(); }
  int obs_dim() const override { return pipeline_->obs_dim(); }
  int act_dim() const override { return inner_->act_dim(); }
  const ObservationPipeline& pipeline() const { return *pipeline_; }

  void Act(const float* obs, int n, float* actions) override {
    if (static_cast<int>(identity_.size()) < n) {
      identity_.resize(n);
      std::iota(identity_.begin(), identity_.end(), 0);
    }
    ActCopies(obs, identity_.data(), n, actions);
  }

  void ActCopies(const float* obs, const int* copies, int n, float* actions) override {
    DTD3_CHECK(frames_ != nullptr && frames_n_ == n)
        << "PipelinePolicy needs ObserveSensorFrames for the " << n << " rows before each act call";
    if (static_cast<int>(starts_.size()) < n) starts_.resize(n);
    states_.resize(static_cast<size_t>(n) * pipeline_->state_dim());  // no allocation once grown
    for (int j = 0; j < n; ++j) {
      const int copy = copies[j];
      starts_[j] = copy < static_cast<int>(pending_start_.size()) ? pending_start_[copy] : 0;
      if (copy < static_cast<int>(pending_start_.size())) pending_start_[copy] = 0;
    }
    pipeline_->Process({n, copies, obs, frames_, starts_.data()}, states_.data());
    frames_ = nullptr;
    inner_->ActCopies(states_.data(), copies, n, actions);
  }

  void BeginEpisode(int copy) override {
    DTD3_CHECK(copy >= 0) << "copy " << copy;
    if (copy >= static_cast<int>(pending_start_.size())) pending_start_.resize(copy + 1, 0);
    pending_start_[copy] = 1;
    inner_->BeginEpisode(copy);
  }

  void ObserveSensorFrames(const env::SensorFrame* const* frames, int n) override {
    frames_ = frames;
    frames_n_ = n;
  }

  int TrackEstimates(int copy, env::TrackEstimate* out, int capacity) const override {
    return pipeline_->TrackEstimates(copy, out, capacity);
  }

 private:
  std::unique_ptr<ObservationPipeline> pipeline_;
  policy::BatchPolicy* inner_;
  const env::SensorFrame* const* frames_ = nullptr;
  int frames_n_ = 0;
  std::vector<uint8_t> pending_start_;  // by copy: BeginEpisode since its last row
  std::vector<uint8_t> starts_;         // by row
  std::vector<float> states_;
  std::vector<int> identity_;
};

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_PIPELINE_POLICY_H_
