// ATREM's input side, torch-free: the predictor's shape (AtremShape), the
// fixed input normalisation, and the per-track history the network reads
// (docs/PERCEPTION.md, "ATREM").
//
// Input of one track: its last T = history_steps PAG-KF states, oldest
// first, each as 6 values
//   [(p_t - p_T) / kAtremPositionScaleM, v_t / kAtremVelocityScaleMps, a_t / kAtremAccelScaleMps2]
// (x then y for each), where p_T is the latest filtered position, the
// anchor: the predicted displacement is relative to it, and the predicted
// position is p_T + displacement. The scales are fixed constants (not taken
// from the configuration), so weights mean the same thing in every process.
// A track with fewer than T states so far (a new track) is padded at the
// front with copies of its oldest state.
//
// Filtered states rather than raw reports: the paper feeds filtered
// kinematics, the actor runs a filter per track anyway, and a raw report
// can be a 5-15 m outlier that would dominate a 6-value step.
#ifndef DTD3_COMMON_PERCEPTION_ATREM_INPUT_H_
#define DTD3_COMMON_PERCEPTION_ATREM_INPUT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "common/env/types.h"
#include "common/perception/pag_kf.h"
#include "idl/config.pb.h"

namespace dtd3::perception {

inline constexpr int kAtremStepFeatures = 6;             // [p, v, a], 2 each
inline constexpr double kAtremPositionScaleM = 10.0;     // ~ T steps at full speed
inline constexpr double kAtremVelocityScaleMps = 2.0;    // threat top speed (default)
inline constexpr double kAtremAccelScaleMps2 = 1.0;      // threat top acceleration (default)
inline constexpr double kAtremDisplacementScaleM = 4.0;  // h dt at top speed (default)

// Sizes and semantics of one predictor; equal shapes give equal layouts.
struct AtremShape {
  int history_steps = 0;    // T
  int embed_width = 0;      // d
  int lstm_hidden = 0;      // per direction; attention width E = 2 x this
  int attention_heads = 0;  // divides E
  int horizon_steps = 0;    // h: the displacement is predicted h steps ahead
  double dt_s = 0.0;        // environment step
  double confidence_sigma_ref_m = 0.0;

  // From perception.predictor, with h = perception.fusion.horizon_steps,
  // sigma_ref = perception.fusion.confidence_sigma_ref_m and dt = env.dt_s.
  static AtremShape FromConfig(const config::PerceptionConfig& perception, const config::EnvConfig& env);
  // FromConfig of the default configuration.
  static AtremShape Default();

  // DTD3_CHECKs, naming the first bad field and its value, the rules
  // config::Validate applies to perception.predictor first.
  void Check() const;

  int input_floats() const { return history_steps * kAtremStepFeatures; }
  int attention_width() const { return 2 * lstm_hidden; }
  double horizon_s() const { return horizon_steps * dt_s; }
  std::string DebugString() const;
};

// A filtered state of one track.
struct TrackKinematics {
  env::Vec2 pos;  // m
  env::Vec2 vel;  // m/s
  env::Vec2 acc;  // m/s^2
  static TrackKinematics FromFilter(const PagKalmanFilter& filter);
};

// The last T states of one track. Allocates in the constructor only; Push
// and Encode are O(1) / O(T) and never allocate. Not thread-safe.
class AtremHistory {
 public:
  // history_steps must be >= 1 (a DTD3_CHECK).
  explicit AtremHistory(int history_steps);

  void Reset();  // forgets every state (new track)
  void Push(const TrackKinematics& state);

  // States pushed since Reset, saturating at T.
  int size() const { return size_; }
  bool empty() const { return size_ == 0; }
  // The newest state (the anchor); check failure when empty.
  const TrackKinematics& latest() const;

  // Writes T x 6 floats, oldest step first, as in the header comment;
  // check failure when empty.
  void Encode(float* row) const;

 private:
  const TrackKinematics& at(int age) const;  // age 0 = newest
  std::vector<TrackKinematics> ring_;
  int next_ = 0;
  int size_ = 0;
};

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_ATREM_INPUT_H_
