// UavEnv: the adversarial 2-D UAV arena (README, docs/ARCHITECTURE.md), with
// Gymnasium semantics (Reset / Step, terminated vs truncated).
//
// Data path of one Step:
//   action [-1,1]^2 -> unicycle dynamics (eq. 1) -> threats move (intents)
//   -> termination / reward / cost -> sensor (noise, outliers) -> 29-d obs.
//
// Actions: a = (a_u, a_w) maps linearly to u = a_u u_max, w = a_w w_max.
// Values outside [-1, 1] are clipped to it and NaN counts as 0; the clipped
// values are what the energy metric sums.
//
// Step order: the threats decide on the state at the start of the step (they
// see the true UAV position and velocity), then UAV and threats move
// simultaneously. Collision, out-of-bounds and goal are tested on the new
// positions only (no swept test; with the defaults a step moves the UAV and a
// threat at most 2.5 m towards each other, less than the 4 m of the smallest
// collision diameter). When several hold in one step the outcome is, by
// precedence: collision > out of bounds > goal.
//   collision:     |p - c| < uav_radius + obstacle radius, any obstacle;
//   out of bounds: p outside [0, arena]^2;
//   goal:          |p - goal| <= goal_radius;
//   timeout:       step count reaches max_steps with none of the above
//                  (truncated, not terminated).
//
// Reward (eq. 3) per step, all terms from RewardConfig:
//   - step_cost + shaping_per_m (d_goal(t-1) - d_goal(t))
//   - edge_penalty min(1, depth / edge_band_m)   when within edge_band_m of a
//                                                wall (depth into the band)
//   - risk_penalty (1 - max(gap, 0) / risk_distance_m)  when the smallest
//                                                gap < risk_distance_m
//   + goal | + crash | + out_of_bounds           on the terminal step.
// Cost: 1 when the smallest gap < cost.safety_margin_m or on collision.
// gap = centre distance - uav radius - obstacle radius (ground truth).
// With no obstacles at all the gap is +infinity (so is min_gap_m).
//
// Reset: start and goal drawn together, uniform in [spawn_margin, arena -
// spawn_margin]^2, until |start - goal| >= min_start_goal_distance_m; heading
// towards the goal +- kHeadingJitterRad, speed 0. Static discs lie inside the
// arena, keep a gap >= static_clearance_m to the UAV at start and at the goal
// and, where possible, do not overlap each other. Threats spawn inside the arena,
// >= spawn_min_distance_m from the start, not overlapping static discs, at
// rest, with track ids 0..n-1 and an intent drawn from intent_weights. An
// infeasible placement after many attempts is a check failure (the config
// validator is expected to reject such configs).
//
// Not thread-safe; one instance per thread. No allocation in Step (nor in
// Reset) once the first Reset has sized the buffers. The same seed gives the
// same episode bit for bit, with any standard library.
#ifndef DTD3_COMMON_ENV_UAV_ENV_H_
#define DTD3_COMMON_ENV_UAV_ENV_H_

#include <cstdint>
#include <vector>

#include "common/env/rng.h"
#include "common/env/sensor.h"
#include "common/env/threat_motion.h"
#include "common/env/types.h"
#include "idl/config.pb.h"

namespace dtd3::env {

// Random spread of the initial heading around the direction to the goal.
inline constexpr double kHeadingJitterRad = 0.5235987755982988;  // 30 degrees

// Builds the observation (29, 34 or 72 values, env.observation) from a
// sensor frame (used by UavEnv; the perception pipeline then substitutes
// the filters' estimates for the threat fields).
// The finite-difference velocity/acceleration of the nearest track needs the
// track's past reports, kept by the caller in an `ObservationHistory`.
struct ObservationHistory {
  // Last three reported positions per track id (finite differences).
  std::vector<Vec2> last_pos, prev_pos, prev2_pos;
  std::vector<int> count;  // reports seen per track, saturating at 3
  // Forgets everything; track ids must then lie in [0, num_tracks).
  void Reset(int num_tracks);
};

// Values per observation for `config.observation()`: kObsDim (29, the
// paper's), kObsDimWithHeadingAndRadii (34) or kObsDimEgocentric (72).
int ObservationDim(const config::EnvConfig& config);

// Writes ObservationDim(config) floats to `obs` (layout: kObs* offsets in types.h), all from
// `frame`, none from ground truth. Each call records the frame's reports in
// `history` (one call per sensor frame); `history` may be null, then the
// nearest track's velocity and acceleration are 0. Velocity is the first
// difference of the nearest track's reports / dt / v_max (0 until it has 2
// reports), acceleration the second difference / dt^2 / u_max (0 until 3).
// Empty obstacle slots hold config.sentinel() in both coordinates.
void BuildObservation(const config::EnvConfig& config, Vec2 goal, const SensorFrame& frame, ObservationHistory* history,
                      float* obs);

class UavEnv {
 public:
  // `config` must have passed config::Validate; it is copied.
  explicit UavEnv(const config::EnvConfig& config);

  // Starts a new episode from `seed`; writes obs_dim() floats to `obs`.
  void Reset(uint64_t seed, float* obs);

  // Advances one step. `action` holds kActDim values (see the header comment
  // for clipping). Writes the next observation to `obs`. Calling Step when
  // done() is a check failure.
  StepResult Step(const float* action, float* obs);

  // Ground truth, for the renderer, the perception teacher and tests.
  const UavState& uav() const { return uav_; }
  Vec2 goal() const { return goal_; }
  const std::vector<StaticObstacle>& static_obstacles() const { return statics_; }
  const std::vector<Threat>& threats() const { return threats_; }
  const SensorFrame& sensor() const { return frame_; }
  const EpisodeMetrics& metrics() const { return metrics_; }
  const config::EnvConfig& config() const { return config_; }
  int step_count() const { return steps_; }
  int obs_dim() const { return obs_dim_; }
  bool done() const { return done_; }

  // Training curriculum: from the next Reset on, each configured threat is
  // placed with probability `p` in [0, 1] (1, the default, places all of
  // them and draws nothing extra, so evaluation episodes are unchanged).
  void set_threat_presence(double p) { threat_presence_ = p; }

  // Training on a mixture of scenarios: from the next Reset on, place
  // `statics` static obstacles and `threats` threats instead of the config's
  // counts (-1: the config's). Counts up to the largest one seen allocate
  // nothing once that many have been placed.
  void set_obstacle_counts(int statics, int threats) {
    statics_override_ = statics;
    threats_override_ = threats;
  }

  // Test hooks: place the world by hand after Reset, then call
  // RefreshObservation to take a fresh sensor frame of the current state
  // (same regime) and rebuild `obs`. It restarts the track history (the hand
  // placement is a discontinuity) and the shaping reference distance; at
  // step 0 it also restarts min_gap_m from the current state. Track ids must
  // lie in [0, number of threats).
  UavState& mutable_uav() { return uav_; }
  void set_goal(Vec2 goal) { goal_ = goal; }
  std::vector<StaticObstacle>& mutable_static_obstacles() { return statics_; }
  std::vector<Threat>& mutable_threats() { return threats_; }
  void RefreshObservation(float* obs);

 private:
  // Config values read in the hot loop.
  struct Params {
    double arena_m, dt_s, v_min, v_max, u_max, w_max, uav_radius_m, goal_radius_m;
    int max_steps;
    double r_goal, r_crash, r_out, shaping_per_m, edge_band_m, edge_penalty, risk_distance_m, risk_penalty, step_cost,
        safety_margin_m;
  };

  void PlaceWorld();
  double MinGap() const;  // smallest true gap to any obstacle
  ThreatContext MakeThreatContext() const;

  config::EnvConfig config_;
  Params p_;
  ThreatParams threat_params_;
  SensorParams sensor_params_;
  Rng rng_;
  UavState uav_;
  Vec2 goal_;
  std::vector<StaticObstacle> statics_;
  std::vector<Threat> threats_;
  SensorFrame frame_;
  ObservationHistory history_;
  EpisodeMetrics metrics_;
  double prev_goal_dist_m_ = 0.0;
  int steps_ = 0;
  int obs_dim_ = kObsDim;
  double threat_presence_ = 1.0;
  int statics_override_ = -1, threats_override_ = -1;
  bool done_ = true;
};

}  // namespace dtd3::env

#endif  // DTD3_COMMON_ENV_UAV_ENV_H_
