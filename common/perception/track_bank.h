// TrackBank: one PagKalmanFilter per dynamic-obstacle track id for one
// environment copy.
//
// Each Step is one sensor frame (one env step of dt): every track seen
// before is predicted one step, then each report updates the filter of its
// own track id; an id seen for the first time gets a free slot and starts
// its filter at the report. A track without a report this frame is
// predicted only (its estimate coasts). Identity comes from the id alone,
// never from distances, so tracks that cross or swap distance order keep
// their filters. Reset forgets every track (episode start).
//
// Capacity is fixed at kCapacity = env::kDynamicSlots tracks per episode
// (the environment never has more threats). More distinct ids in one
// episode, or one id twice in a frame, is a check failure: the sensor frame
// comes from the simulator in this process, so either is a bug.
//
// Not thread-safe; one instance per environment copy. Step is
// O(kCapacity x reports) for the id look-up plus one filter step per track,
// and never allocates.
#ifndef DTD3_COMMON_PERCEPTION_TRACK_BANK_H_
#define DTD3_COMMON_PERCEPTION_TRACK_BANK_H_

#include <array>
#include <vector>

#include "common/env/types.h"
#include "common/perception/pag_kf.h"

namespace dtd3::perception {

class TrackBank {
 public:
  static constexpr int kCapacity = env::kDynamicSlots;

  explicit TrackBank(const PagKfParams& params = {});

  // Forgets every track; the next Step starts them afresh.
  void Reset();

  // One frame: `count` reports of the tracks observed this step.
  void Step(const env::TrackReport* reports, int count);
  // Every report of the frame counts as observed.
  void Step(const std::vector<env::TrackReport>& reports) { Step(reports.data(), static_cast<int>(reports.size())); }

  // The filter of `track_id`, or null when the id has not been seen since Reset.
  const PagKalmanFilter* Find(int track_id) const;

  // Tracks seen since Reset, in order of first sight: slot i in [0, size()).
  int size() const { return size_; }
  int track_id(int slot) const { return ids_[slot]; }
  const PagKalmanFilter& filter(int slot) const { return filters_[slot]; }
  // Frames since the slot's last report (0 = updated in the latest Step).
  int frames_since_report(int slot) const { return frames_since_report_[slot]; }
  // The gate's verdict at the slot's latest report.
  const UpdateInfo& last_update(int slot) const { return last_update_[slot]; }

 private:
  int SlotOf(int track_id) const;  // -1 when unseen

  std::array<PagKalmanFilter, kCapacity> filters_;
  std::array<int, kCapacity> ids_{};
  std::array<int, kCapacity> frames_since_report_{};
  std::array<UpdateInfo, kCapacity> last_update_{};
  std::array<bool, kCapacity> reported_{};  // scratch of one Step
  int size_ = 0;
};

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_TRACK_BANK_H_
