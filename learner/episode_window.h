// EpisodeWindow: the learner's running episode statistics (its status
// line's return, cost, outcome rates, speed and length), over the last
// `window` episode reports.
#ifndef DTD3_LEARNER_EPISODE_WINDOW_H_
#define DTD3_LEARNER_EPISODE_WINDOW_H_

#include <cstddef>
#include <cstdint>
#include <deque>

#include "common/env/types.h"
#include "idl/dds/wire.h"

namespace dtd3::learner {

// Running means over the last `window` episodes.
class EpisodeWindow {
 public:
  explicit EpisodeWindow(size_t window) : window_(window) {}
  void Add(const wire::EpisodeReport& e) {
    items_.push_back(e);
    if (items_.size() > window_) items_.pop_front();
    ++total_;
  }
  double Mean(double (wire::EpisodeReport::*field)() const) const {
    if (items_.empty()) return 0;
    double s = 0;
    for (const auto& e : items_) s += (e.*field)();
    return s / items_.size();
  }
  // Fraction of the window's episodes that ended with `outcome`.
  double Rate(env::Outcome outcome) const {
    if (items_.empty()) return 0;
    double s = 0;
    for (const auto& e : items_) s += e.outcome() == static_cast<int32_t>(outcome);
    return s / items_.size();
  }
  // Mean over episodes of trajectory length / flight time: how fast the
  // policy flies (a policy that learned to hover shows it here first).
  double MeanSpeed() const {
    if (items_.empty()) return 0;
    double s = 0;
    for (const auto& e : items_) s += e.flight_time_s() > 0 ? e.trajectory_m() / e.flight_time_s() : 0.0;
    return s / items_.size();
  }
  double MeanSteps() const {
    if (items_.empty()) return 0;
    double s = 0;
    for (const auto& e : items_) s += e.steps();
    return s / items_.size();
  }
  uint64_t total() const { return total_; }

 private:
  size_t window_;
  std::deque<wire::EpisodeReport> items_;
  uint64_t total_ = 0;
};

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_EPISODE_WINDOW_H_
