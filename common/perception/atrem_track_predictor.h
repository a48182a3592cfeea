// AtremTrackPredictor: ATREM (atrem.h) behind the pipeline's TrackPredictor
// seam (perception_pipeline.h), so the actors and `dtd3 eval` predict every
// threat track with the network in one forward call per tick.
//
// Data path of one Predict(tracks, n):
//   for each track: its (copy, track id) history (a copy's histories are
//   forgotten when one of its tracks arrives with episode_start) <- the
//   track's filtered state after this frame (TrackKinematics::FromFilter)
//   -> the history encoded as one input row [T x 6]
//   -> one AtremPredictor::Forward over the n rows
//   -> position = anchor p_T (the filtered position) + displacement,
//      confidence = exp(-sigma / sigma_ref).
// Each track must appear at most once per call (the pipeline guarantees it);
// every call is one step of every listed track's history.
//
// A copy keeps at most TrackBank::kCapacity histories; a new track id in a
// full copy replaces the history updated least recently. Buffers grow with
// the largest call and the number of copies seen; after that Predict
// allocates nothing (the network's forward is AtremInference's, which
// allocates only when a call is larger than every earlier one, or after the
// weights changed; atrem_no_alloc_test.cc). Not thread-safe.
#ifndef DTD3_COMMON_PERCEPTION_ATREM_TRACK_PREDICTOR_H_
#define DTD3_COMMON_PERCEPTION_ATREM_TRACK_PREDICTOR_H_

#include <cstdint>
#include <vector>

#include "common/perception/atrem.h"
#include "common/perception/atrem_input.h"
#include "common/perception/perception_pipeline.h"

namespace dtd3::perception {

class AtremTrackPredictor final : public TrackPredictor {
 public:
  // The network starts from the seed's weights; load trained ones with
  // network().LoadFlatParameters. A bad shape is a DTD3_CHECK.
  explicit AtremTrackPredictor(const AtremShape& shape, uint64_t seed = 1);

  void Predict(const PredictorTrack* tracks, int n, TrackPrediction* out) override;

  AtremPredictor& network() { return network_; }
  const AtremPredictor& network() const { return network_; }
  // Forward calls so far (one per Predict with n > 0).
  int64_t forward_calls() const { return forward_calls_; }

 private:
  struct Entry {
    int track_id = -1;  // -1: free
    int64_t last_call = -1;
    AtremHistory history;
    explicit Entry(int history_steps) : history(history_steps) {}
  };
  struct CopyHistories {
    std::vector<Entry> entries;
    int64_t reset_call = -1;
  };
  Entry& Find(CopyHistories& copy, int track_id);

  AtremPredictor network_;
  std::vector<CopyHistories> copies_;  // by copy id
  std::vector<float> rows_;            // [n, T x 6]
  std::vector<float> displacement_, sigma_, confidence_;
  std::vector<env::Vec2> anchors_;
  int64_t calls_ = 0, forward_calls_ = 0;
};

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_ATREM_TRACK_PREDICTOR_H_
