#include "common/perception/track_bank.h"

#include "common/util/check.h"

namespace dtd3::perception {

TrackBank::TrackBank(const PagKfParams& params) {
  filters_.fill(PagKalmanFilter(params));
  Reset();
}

void TrackBank::Reset() {
  size_ = 0;
  ids_.fill(-1);
  frames_since_report_.fill(0);
  last_update_.fill(UpdateInfo{});
}

int TrackBank::SlotOf(int track_id) const {
  for (int i = 0; i < size_; ++i) {
    if (ids_[i] == track_id) return i;
  }
  return -1;
}

const PagKalmanFilter* TrackBank::Find(int track_id) const {
  const int slot = SlotOf(track_id);
  return slot < 0 ? nullptr : &filters_[slot];
}

void TrackBank::Step(const env::TrackReport* reports, int count) {
  DTD3_CHECK(count >= 0 && count <= kCapacity) << count << " reports, capacity " << kCapacity;
  const int known = size_;  // tracks that existed before this frame
  for (int i = 0; i < known; ++i) {
    filters_[i].Predict();
    ++frames_since_report_[i];
    reported_[i] = false;
  }
  for (int r = 0; r < count; ++r) {
    const env::TrackReport& report = reports[r];
    int slot = SlotOf(report.track_id);
    if (slot < 0) {
      DTD3_CHECK(size_ < kCapacity) << "track id " << report.track_id << ": more than " << kCapacity
                                    << " tracks since Reset";
      slot = size_++;
      ids_[slot] = report.track_id;
      filters_[slot].Start(report.pos);
      last_update_[slot] = UpdateInfo{};
    } else {
      // Slots created in this frame are marked reported at creation.
      DTD3_CHECK(!reported_[slot]) << "track id " << report.track_id << " reported twice in one frame";
      last_update_[slot] = filters_[slot].Update(report.pos);
    }
    reported_[slot] = true;
    frames_since_report_[slot] = 0;
  }
}

}  // namespace dtd3::perception
