#include "common/perception/atrem_input.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "common/util/check.h"

namespace dtd3::perception {
namespace {

// Shapes come from a validated configuration (perception.predictor,
// common/config/validate.cc): a bad one here is a bug.
template <typename T>
void Require(bool ok, const char* field, T value, const std::string& rule) {
  DTD3_CHECK(ok) << "AtremShape." << field << " (" << value << ") " << rule;
}

}  // namespace

AtremShape AtremShape::FromConfig(const config::PerceptionConfig& perception, const config::EnvConfig& env) {
  const config::AtremConfig& a = perception.predictor();
  AtremShape s;
  s.history_steps = a.history_steps();
  s.embed_width = a.embed_width();
  s.lstm_hidden = a.lstm_hidden();
  s.attention_heads = a.attention_heads();
  s.horizon_steps = perception.fusion().horizon_steps();
  s.dt_s = env.dt_s();
  s.confidence_sigma_ref_m = perception.fusion().confidence_sigma_ref_m();
  return s;
}

AtremShape AtremShape::Default() { return FromConfig(config::PerceptionConfig(), config::EnvConfig()); }

void AtremShape::Check() const {
  Require(history_steps >= 2 && history_steps <= 64, "history_steps", history_steps, "must be in [2, 64]");
  Require(embed_width >= 1 && embed_width <= 1024, "embed_width", embed_width, "must be in [1, 1024]");
  Require(lstm_hidden >= 1 && lstm_hidden <= 1024, "lstm_hidden", lstm_hidden, "must be in [1, 1024]");
  Require(attention_heads >= 1 && attention_width() % attention_heads == 0, "attention_heads", attention_heads,
          "must be >= 1 and divide 2 * lstm_hidden (" + std::to_string(attention_width()) + ")");
  Require(horizon_steps >= 1 && horizon_steps <= 32, "horizon_steps", horizon_steps, "must be in [1, 32]");
  Require(std::isfinite(dt_s) && dt_s > 0, "dt_s", dt_s, "must be > 0");
  Require(std::isfinite(confidence_sigma_ref_m) && confidence_sigma_ref_m > 0, "confidence_sigma_ref_m",
          confidence_sigma_ref_m, "must be > 0");
}

std::string AtremShape::DebugString() const {
  std::ostringstream out;
  out << "T=" << history_steps << " d=" << embed_width << " lstm=" << lstm_hidden << " heads=" << attention_heads
      << " h=" << horizon_steps << " dt=" << dt_s << " sigma_ref=" << confidence_sigma_ref_m;
  return out.str();
}

TrackKinematics TrackKinematics::FromFilter(const PagKalmanFilter& filter) {
  return {filter.position(), filter.velocity(), filter.acceleration()};
}

AtremHistory::AtremHistory(int history_steps) {
  DTD3_CHECK(history_steps >= 1) << "AtremHistory history_steps (" << history_steps << ") must be >= 1";
  ring_.resize(history_steps);
}

void AtremHistory::Reset() {
  next_ = 0;
  size_ = 0;
}

void AtremHistory::Push(const TrackKinematics& state) {
  ring_[next_] = state;
  next_ = (next_ + 1) % static_cast<int>(ring_.size());
  if (size_ < static_cast<int>(ring_.size())) ++size_;
}

const TrackKinematics& AtremHistory::at(int age) const {
  const int n = static_cast<int>(ring_.size());
  return ring_[((next_ - 1 - age) % n + n) % n];
}

const TrackKinematics& AtremHistory::latest() const {
  DTD3_CHECK(size_ > 0) << "AtremHistory::latest on an empty history";
  return at(0);
}

void AtremHistory::Encode(float* row) const {
  DTD3_CHECK(size_ > 0) << "AtremHistory::Encode on an empty history";
  const int t_steps = static_cast<int>(ring_.size());
  const env::Vec2 anchor = at(0).pos;
  for (int t = 0; t < t_steps; ++t) {
    // Step t of T (oldest first) has age T - 1 - t; older than the oldest
    // pushed state repeats that state.
    const int age = std::min(t_steps - 1 - t, size_ - 1);
    const TrackKinematics& s = at(age);
    float* out = row + t * kAtremStepFeatures;
    out[0] = static_cast<float>((s.pos.x - anchor.x) / kAtremPositionScaleM);
    out[1] = static_cast<float>((s.pos.y - anchor.y) / kAtremPositionScaleM);
    out[2] = static_cast<float>(s.vel.x / kAtremVelocityScaleMps);
    out[3] = static_cast<float>(s.vel.y / kAtremVelocityScaleMps);
    out[4] = static_cast<float>(s.acc.x / kAtremAccelScaleMps2);
    out[5] = static_cast<float>(s.acc.y / kAtremAccelScaleMps2);
  }
}

}  // namespace dtd3::perception
