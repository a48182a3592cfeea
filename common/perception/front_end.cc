#include "common/perception/front_end.h"

#include <memory>

#include "common/perception/atrem_model.h"
#include "common/perception/atrem_track_predictor.h"
#include "common/perception/perception_pipeline.h"

namespace dtd3::perception {
namespace {

// A pipeline that owns the predictor its PerceptionPipeline borrows.
class AtremFrontEnd final : public ObservationPipeline {
 public:
  AtremFrontEnd(const config::Config& config, int expected_copies)
      : predictor_(std::make_unique<AtremTrackPredictor>(AtremShape::FromConfig(config.perception(), config.env()),
                                                         config.perception().predictor().seed())) {
    LoadAtremModel(config.perception().atrem_init(), &predictor_->network());
    pipeline_ = std::make_unique<PerceptionPipeline>(config, expected_copies, predictor_.get());
  }
  int obs_dim() const override { return pipeline_->obs_dim(); }
  int state_dim() const override { return pipeline_->state_dim(); }
  void Process(const PipelineRows& rows, float* states) override { pipeline_->Process(rows, states); }

 private:
  std::unique_ptr<AtremTrackPredictor> predictor_;  // declared first: outlives the pipeline
  std::unique_ptr<PerceptionPipeline> pipeline_;
};

}  // namespace

std::unique_ptr<ObservationPipeline> MakePerceptionFrontEnd(const config::Config& config, int expected_copies) {
  if (config.perception().atrem()) return std::make_unique<AtremFrontEnd>(config, expected_copies);
  return MakeObservationPipeline(config, expected_copies);
}

}  // namespace dtd3::perception
