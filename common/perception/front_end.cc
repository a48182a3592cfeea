#include "common/perception/front_end.h"

#include <memory>

#include "common/config/config.h"
#include "common/perception/atrem_model.h"
#include "common/perception/atrem_track_predictor.h"
#include "common/perception/perception_pipeline.h"

namespace dtd3::perception {
namespace {

// A pipeline that owns the predictor its PerceptionPipeline borrows.
class AtremFrontEnd final : public ObservationPipeline {
 public:
  AtremFrontEnd(const config::Config& config, int expected_copies, const std::string& model_dir)
      : predictor_(std::make_unique<AtremTrackPredictor>(AtremShape::FromConfig(config.perception(), config.env()),
                                                         config.perception().predictor().seed())) {
    if (!model_dir.empty()) {
      // A model the process cannot start without: its start-up error, naming
      // the setting when the directory came from the configuration.
      if (const util::Status st = LoadAtremModel(model_dir, &predictor_->network()); !st.ok()) {
        throw config::ConfigError((model_dir == config.perception().atrem_init()
                                       ? "perception.atrem_init (" + model_dir + ") cannot be loaded: "
                                       : std::string()) +
                                  st.message());
      }
    }
    pipeline_ = std::make_unique<PerceptionPipeline>(config, expected_copies, predictor_.get());
  }
  int obs_dim() const override { return pipeline_->obs_dim(); }
  int state_dim() const override { return pipeline_->state_dim(); }
  void Process(const PipelineRows& rows, float* states) override { pipeline_->Process(rows, states); }
  int TrackEstimates(int copy, env::TrackEstimate* out, int capacity) const override {
    return pipeline_->TrackEstimates(copy, out, capacity);
  }
  AtremPredictor* network() { return &predictor_->network(); }

 private:
  std::unique_ptr<AtremTrackPredictor> predictor_;  // declared first: outlives the pipeline
  std::unique_ptr<PerceptionPipeline> pipeline_;
};

}  // namespace

PerceptionFrontEnd BuildPerceptionFrontEnd(const config::Config& config, int expected_copies,
                                           const std::string& atrem_model_dir) {
  PerceptionFrontEnd front;
  if (config.perception().atrem()) {
    const std::string dir = atrem_model_dir.empty() ? config.perception().atrem_init() : atrem_model_dir;
    auto atrem = std::make_unique<AtremFrontEnd>(config, expected_copies, dir);
    front.atrem = atrem->network();
    front.pipeline = std::move(atrem);
  } else {
    front.pipeline = MakeObservationPipeline(config, expected_copies);
  }
  return front;
}

std::unique_ptr<ObservationPipeline> MakePerceptionFrontEnd(const config::Config& config, int expected_copies) {
  return BuildPerceptionFrontEnd(config, expected_copies).pipeline;
}

}  // namespace dtd3::perception
