#include "common/perception/atrem_track_predictor.h"

#include <stdexcept>
#include <string>

#include "common/perception/track_bank.h"
#include "common/util/check.h"

namespace dtd3::perception {

AtremTrackPredictor::AtremTrackPredictor(const AtremShape& shape, uint64_t seed) : network_(shape, seed) {}

AtremTrackPredictor::Entry& AtremTrackPredictor::Find(CopyHistories& copy, int track_id) {
  Entry* free_entry = nullptr;
  Entry* oldest = nullptr;
  for (Entry& e : copy.entries) {
    if (e.track_id == track_id) return e;
    if (e.track_id < 0 && free_entry == nullptr) free_entry = &e;
    if (oldest == nullptr || e.last_call < oldest->last_call) oldest = &e;
  }
  Entry& e = free_entry != nullptr ? *free_entry : *oldest;
  e.track_id = track_id;
  e.history.Reset();
  return e;
}

void AtremTrackPredictor::Predict(const PredictorTrack* tracks, int n, TrackPrediction* out) {
  DTD3_CHECK(n >= 0) << "AtremTrackPredictor::Predict: n (" + std::to_string(n) + ") must be >= 0";
  ++calls_;
  if (n == 0) return;
  const int width = network_.shape().input_floats();
  const int history_steps = network_.shape().history_steps;
  if (rows_.size() < static_cast<size_t>(n) * width) {
    rows_.resize(static_cast<size_t>(n) * width);
    displacement_.resize(2 * static_cast<size_t>(n));
    sigma_.resize(n);
    confidence_.resize(n);
    anchors_.resize(n);
  }
  for (int i = 0; i < n; ++i) {
    const PredictorTrack& t = tracks[i];
    DTD3_CHECK(t.copy >= 0 && t.filter != nullptr) << "track " << i << ": bad copy " << t.copy << " or no filter";
    if (static_cast<size_t>(t.copy) >= copies_.size()) copies_.resize(t.copy + 1);
    CopyHistories& copy = copies_[t.copy];
    if (copy.entries.empty()) copy.entries.assign(TrackBank::kCapacity, Entry(history_steps));
    if (t.episode_start && copy.reset_call != calls_) {
      for (Entry& e : copy.entries) e.track_id = -1;
      copy.reset_call = calls_;
    }
    Entry& e = Find(copy, t.track_id);
    DTD3_CHECK(e.last_call != calls_) << "track " << t.track_id << " of copy " << t.copy << " listed twice";
    e.last_call = calls_;
    e.history.Push(TrackKinematics::FromFilter(*t.filter));
    e.history.Encode(rows_.data() + static_cast<size_t>(i) * width);
    anchors_[i] = e.history.latest().pos;
  }
  network_.Forward(rows_.data(), n, {displacement_.data(), sigma_.data(), confidence_.data()});
  ++forward_calls_;
  for (int i = 0; i < n; ++i) {
    out[i].position = {anchors_[i].x + displacement_[2 * i], anchors_[i].y + displacement_[2 * i + 1]};
    out[i].confidence = confidence_[i];
  }
}

}  // namespace dtd3::perception
