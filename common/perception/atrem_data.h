// Labelled samples for ATREM, made in hindsight from the simulator
// (torch-free; docs/PERCEPTION.md, "ATREM").
//
// Data path for one environment copy and one step t:
//   sensor frame -> TrackBank (one PAG-KF per track id) -> AtremHistory per
//   track (its filtered states) -> encoded input row and anchor p_T held in
//   a delay line -> at step t + h the simulator's true position of the same
//   track id gives the label  target = p_true(t + h) - p_T.
// The label is relative to the filtered anchor, so a prediction is judged
// against the truth, filter error included. A sample whose track's episode
// ends before t + h gets no label and is dropped.
//
// Besides the label, each sample carries the two baselines the tests
// compare with, both from the same filter at step t: constant velocity
// (v_T h dt) and the filter's own constant-acceleration extrapolation
// (PagKalmanFilter::PredictAhead(h) - p_T), and for analysis the threat's
// intent and the noise regime at t, and how far the true path bends away
// from the true constant-velocity path over the horizon (manoeuvre_m).
//
// AtremLabeler is the seam for actors that stream samples to the learner;
// GenerateAtremDataset flies whole episodes with a scripted UAV for tests
// and offline pre-training.
#ifndef DTD3_COMMON_PERCEPTION_ATREM_DATA_H_
#define DTD3_COMMON_PERCEPTION_ATREM_DATA_H_

#include <array>
#include <cstdint>
#include <vector>

#include "common/env/types.h"
#include "common/perception/atrem_input.h"
#include "common/perception/track_bank.h"
#include "idl/config.pb.h"

namespace dtd3::perception {

// Column-wise samples; every per-sample array has size() rows.
struct AtremDataset {
  int input_floats = 0;         // T x 6
  std::vector<float> inputs;    // [n, T x 6], encoded as in atrem_input.h
  std::vector<float> target_m;  // [n, 2] true displacement at h from the anchor
  std::vector<float> anchor_m;  // [n, 2] filtered position p_T the sample is relative to
  std::vector<float> cv_m;      // [n, 2] constant-velocity displacement v_T h dt
  std::vector<float> kf_m;      // [n, 2] filter extrapolation PredictAhead(h) - p_T
  std::vector<float> manoeuvre_m;  // [n] |p_true(t+h) - (p_true(t) + v_true(t) h dt)|
  std::vector<uint8_t> intent;  // [n] env::Intent at t
  std::vector<uint8_t> storm;   // [n] 1 when the sensor was in the storm regime at t
  std::vector<uint8_t> full_history;  // [n] 1 when the track had T real states at t

  int size() const { return static_cast<int>(storm.size()); }
  void Clear();
  // Appends sample i of `other` (same input_floats; check failure otherwise).
  void AppendFrom(const AtremDataset& other, int i);
};

// Hindsight labels for one environment copy. Not thread-safe. Step costs
// one TrackBank step plus O(tracks x T); it appends to `out` (amortised
// allocation there only).
class AtremLabeler {
 public:
  AtremLabeler(const AtremShape& shape, const PagKfParams& filter);

  // Episode start: forgets tracks and pending samples.
  void Reset();

  // One sensor frame (including the episode's first, from Reset) and the
  // ground truth of the same instant. Samples whose label became known now
  // are appended to `out`.
  void Step(const env::SensorFrame& frame, const std::vector<env::Threat>& truth, AtremDataset* out);

  const TrackBank& tracks() const { return bank_; }

 private:
  struct Pending {
    bool valid = false;
    int track_id = -1;
    std::vector<float> input;
    env::Vec2 anchor, cv, kf, true_pos, true_vel;
    uint8_t intent = 0, storm = 0, full_history = 0;
  };
  static constexpr int kTracks = TrackBank::kCapacity;

  AtremShape shape_;
  TrackBank bank_;
  std::vector<AtremHistory> histories_;  // by TrackBank slot
  // Delay line of h + 1 steps x kTracks; row (step % (h + 1)).
  std::vector<std::array<Pending, kTracks>> pending_;
  int64_t step_ = 0;
};

struct AtremDataOptions {
  int episodes = 100;
  uint64_t first_seed = 1;  // episode e uses seed first_seed + e
};

// Flies `options.episodes` episodes of `config.env()` with a UAV that heads
// for the goal at full thrust while weaving (amplitude and period drawn per
// episode from its seed, so the hunting threats turn), and labels every
// track at every step. Filter from config.perception().filter(), shape from
// AtremShape::FromConfig. Deterministic in the options. `config` must have
// passed config::Validate.
AtremDataset GenerateAtremDataset(const config::Config& config, const AtremDataOptions& options);

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_ATREM_DATA_H_
