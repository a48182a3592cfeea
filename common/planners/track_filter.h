// TrackFilter: a small multi-target tracker over the observation's
// distance-sorted dynamic-obstacle slots, for planners that see only the
// 29-value observation (MpcPlanner). The slots carry no track ids and are
// re-sorted every tick, so each tick's reports are associated with the
// tracks by the assignment of least total squared distance (exhaustive over
// at most kMaxTracks! permutations, distances capped at a gate so one far
// report cannot distort the rest).
//
// Each track is a Kalman filter (isotropic: one 2x2 position-velocity
// covariance shared by both axes, white-acceleration process noise) whose
// prediction mixes three motion models of the threats,
// as a simple interacting-multiple-model filter: constant velocity (PATROL,
// ERRATIC, a loitering AMBUSH), PURSUIT (steer at max speed towards the UAV)
// and INTERCEPT (towards the UAV's position predicted at the interception
// time), the last two accelerating at most max_accel. Model probabilities
// follow the innovations' likelihoods, with switches at the intent
// dwell rate; the spread of the models' predictions is added to the
// covariance. The hunting models need the UAV's state at the start of the
// step just observed (what the threats reacted to), passed as a
// TrackContext; without one every track is predicted at constant velocity.
// The
// sensor's noise regime (calm / storm, one Markov chain for all tracks) is
// filtered as a two-state hidden Markov model from the innovations; each
// report is tested against an outlier model (uniform ring of
// outlier_min_m..outlier_max_m, probability outlier_prob) and an outlier
// only lets its track coast. A track that sees kReinitAfterOutliers outliers
// in a row is restarted at its latest report (it had lost its target).
// The number of tracks follows the number of reports (the sensor reports
// every threat every tick when there are at most kDynamicSlots of them).
//
// Not thread-safe; one instance per environment copy. Update costs
// O(kMaxTracks! kMaxTracks) <= 600 multiply-adds and never allocates.
#ifndef DTD3_COMMON_PLANNERS_TRACK_FILTER_H_
#define DTD3_COMMON_PLANNERS_TRACK_FILTER_H_

#include <array>

#include "common/env/types.h"
#include "idl/config.pb.h"

namespace dtd3::planners {

struct TrackFilterParams {
  double dt_s = 0.5;
  double calm_std_m = 0.0;   // measurement noise std, calm regime
  double storm_std_m = 0.0;  // measurement noise std, storm regime
  double p_calm_to_storm = 0.0;
  double p_storm_to_calm = 0.0;
  double outlier_prob = 0.0;
  double outlier_min_m = 0.0;
  double outlier_max_m = 0.0;
  double accel_std_mps2 = 0.7;  // process noise (white acceleration)
  double max_speed_mps = 2.0;   // estimated speeds are clipped to this
  double gate_m = 8.0;          // association distances are capped here
  double max_accel_mps2 = 1.0;  // hunting models: steering limit
  double max_lead_s = 10.0;     // INTERCEPT: lead-time cap
  double switch_prob = 0.025;   // per-step probability of a model switch

  // The sensor model of `env` (noise OFF: exact reports, no outliers).
  static TrackFilterParams FromConfig(const config::EnvConfig& env, double accel_std_mps2);
};

// Motion models of a track.
enum TrackModel : int { kConstantVelocity = 0, kPursuit = 1, kIntercept = 2 };
inline constexpr int kNumTrackModels = 3;

struct Track {
  env::Vec2 pos;                                     // estimated position (m)
  env::Vec2 vel;                                     // estimated velocity (m/s)
  double var_pp = 0, var_pv = 0, var_vv = 0;         // per-axis covariance
  std::array<double, kNumTrackModels> model_prob{};  // TrackModel probabilities
  int age = 0;                                       // updates since the track started
  int outliers_in_row = 0;
};

// The UAV's state at the start of the step the new reports follow.
struct TrackContext {
  bool valid = false;
  env::Vec2 uav_pos;  // m
  env::Vec2 uav_vel;  // m/s
};

class TrackFilter {
 public:
  static constexpr int kMaxTracks = env::kDynamicSlots;
  static constexpr int kReinitAfterOutliers = 3;

  explicit TrackFilter(const TrackFilterParams& params = {});

  // Forgets every track; the next Update is the first frame of an episode
  // (threats start at rest). The regime belief restarts from the chain's
  // stationary distribution.
  void Reset();

  // One sensor frame: `m` reported absolute positions (m), any order; at
  // most kMaxTracks are used. `context`: see the header comment.
  void Update(const env::Vec2* reports, int m, const TrackContext& context = {});

  int size() const { return size_; }
  const Track& track(int i) const { return tracks_[i]; }
  double storm_probability() const { return p_storm_; }
  // Reports judged outliers since Reset.
  int outliers() const { return outliers_; }

 private:
  void Predict(const TrackContext& context);
  void StartTrack(Track* t, env::Vec2 pos, bool at_rest) const;
  double RegimeVariance() const;

  TrackFilterParams p_;
  std::array<Track, kMaxTracks> tracks_{};
  // Scratch of one Update: each model's predicted position, and the
  // predicted position variance before the models' spread is added.
  env::Vec2 model_pos_[kMaxTracks][kNumTrackModels];
  double model_var_[kMaxTracks] = {};
  int size_ = 0;
  bool first_frame_ = true;
  double p_storm_ = 0.0;
  int outliers_ = 0;
};

}  // namespace dtd3::planners

#endif  // DTD3_COMMON_PLANNERS_TRACK_FILTER_H_
