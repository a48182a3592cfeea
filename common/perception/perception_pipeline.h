// PerceptionPipeline: the perception front end as an ObservationPipeline,
// shared by the actors and by evaluation (docs/PERCEPTION.md).
//
// Data path of one Process call (n rows, see observation_pipeline.h):
//   for each row: episode start -> TrackBank::Reset; the frame's reports ->
//   TrackBank::Step (one PAG-KF per track id, predict-only for a missed one)
//   -> the row's state: the raw observation, with (pag_kf on) the threat
//   positions, the nearest threat's velocity and acceleration and (EGOCENTRIC
//   layout) the body-frame threat slots replaced by the filters' estimates,
//   threats ordered by estimated distance
//   -> (future block on) every track of every row in one list -> one
//   TrackPredictor::Predict call for all of them (atrem on), or the filter's
//   own extrapolation and confidence (fusion.h, atrem off) -> the 5 future
//   positions and 5 confidences, in the same slot order.
// The layout is policy::PolicyStateLayoutFor(config); state_dim() equals
// policy::PolicyStateDim(config).
//
// TrackPredictor is the seam where ATREM enters: one call per tick over all
// K x (threats) tracks. With pag_kf on its prediction is fused with the
// filter (FusePrediction, paper eq. 11-12); with pag_kf off it is used
// directly. ATREM itself enters through AtremTrackPredictor
// (atrem_track_predictor.h, built by front_end.h); the tests exercise the
// seam with a test predictor too.
//
// Per-copy state (a TrackBank of kDynamicSlots filters, ~12 KB) is created
// the first time a copy id appears; a copy's first row must start an
// episode (check failure otherwise, as is a repeated copy in one call).
// After every copy has been seen and the largest batch has been processed,
// Process allocates nothing. Cost per row: one TrackBank::Step plus one
// FilterExtrapolation (O(h)) per track. Not thread-safe.
#ifndef DTD3_COMMON_PERCEPTION_PERCEPTION_PIPELINE_H_
#define DTD3_COMMON_PERCEPTION_PERCEPTION_PIPELINE_H_

#include <array>
#include <memory>
#include <vector>

#include "common/perception/fusion.h"
#include "common/perception/observation_pipeline.h"
#include "common/perception/track_bank.h"
#include "common/policy/state_dim.h"
#include "idl/config.pb.h"

namespace dtd3::perception {

// One track handed to a TrackPredictor.
struct PredictorTrack {
  int copy = 0;
  int track_id = 0;
  bool episode_start = false;                // the copy's episode began with this frame
  const PagKalmanFilter* filter = nullptr;   // the track's filter after this frame
  const env::TrackReport* report = nullptr;  // this frame's report, null when missed
};

struct TrackPrediction {
  env::Vec2 position;       // m, world frame, fusion.horizon_steps ahead
  double confidence = 0.0;  // in [0, 1]
};

// The seam for ATREM (not built yet). Implementations keep their own
// per-(copy, track id) histories; a track with episode_start begins a new one.
class TrackPredictor {
 public:
  virtual ~TrackPredictor() = default;
  // One call per Process: `n` tracks in, `n` predictions out (same order).
  virtual void Predict(const PredictorTrack* tracks, int n, TrackPrediction* out) = 0;
};

class PerceptionPipeline : public ObservationPipeline {
 public:
  // `config` must have passed config::Validate, except that perception.atrem
  // may be on when `predictor` (borrowed, outlives the pipeline) is given.
  // atrem on without a predictor, or a predictor with atrem off, is a
  // DTD3_CHECK (the front end's builder pairs them, front_end.h). `expected_copies` only reserves.
  explicit PerceptionPipeline(const config::Config& config, int expected_copies = 1,
                              TrackPredictor* predictor = nullptr);

  int obs_dim() const override { return layout_.obs_dim; }
  int state_dim() const override { return layout_.size(); }
  void Process(const PipelineRows& rows, float* states) override;
  // One entry per track seen since the copy's episode start (bank slot
  // order): the filter's position and, when the layout has the future block
  // and the track was in the copy's latest state, its fused prediction.
  int TrackEstimates(int copy, env::TrackEstimate* out, int capacity) const override;

  const policy::PolicyStateLayout& layout() const { return layout_; }
  // The filters of copy `copy` (for tests and the renderer); check failure
  // for a copy never seen.
  const TrackBank& bank(int copy) const;

 private:
  static constexpr int kSlots = env::kDynamicSlots;
  struct RowScratch {
    std::array<int, kSlots> slot{};  // bank slots, nearest first
    int count = 0;
    int first_prediction = 0;  // into predictions_
  };

  void EnsureCopy(int copy);
  void OrderTracks(const TrackBank& bank, const env::SensorFrame& frame, RowScratch* row) const;
  void WriteFiltered(const TrackBank& bank, const env::SensorFrame& frame, const RowScratch& row, float* state) const;
  // Also keeps each slot's prediction in `kept` (for TrackEstimates).
  void WriteFuture(const TrackBank& bank, const env::SensorFrame& frame, const RowScratch& row, float* state,
                   std::array<TrackPrediction, kSlots>* kept, std::array<uint8_t, kSlots>* kept_valid) const;

  policy::PolicyStateLayout layout_;
  PagKfParams filter_params_;
  FusionParams fusion_;
  TrackPredictor* predictor_;
  double inv_arena_, inv_vmax_, inv_umax_;
  float sentinel_;
  bool egocentric_;  // env.observation EGOCENTRIC: the body-frame threat slots come from the filters too
  double uav_radius_m_, threat_radius_m_;
  std::vector<TrackBank> banks_;  // by copy id
  std::vector<uint8_t> started_;  // by copy id
  std::vector<uint8_t> in_call_;  // by copy id: scratch of one Process
  std::vector<std::array<TrackPrediction, kSlots>> kept_;  // by copy id, bank slot: latest prediction
  std::vector<std::array<uint8_t, kSlots>> kept_valid_;    // by copy id, bank slot
  std::vector<RowScratch> rows_;  // by row: scratch of one Process
  std::vector<PredictorTrack> predictor_tracks_;
  std::vector<TrackPrediction> predictions_;
};

// IdentityPipeline when both perception switches are off, else a
// PerceptionPipeline (same arguments).
std::unique_ptr<ObservationPipeline> MakeObservationPipeline(const config::Config& config, int expected_copies = 1,
                                                             TrackPredictor* predictor = nullptr);

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_PERCEPTION_PIPELINE_H_
