// Motion of the dynamic obstacles ("threats") under their hidden intents.
// Used by UavEnv; separate so that the behaviours can
// be read, and tested, one intent at a time.
//
// Every intent is a desired velocity v_des (ERRATIC: a held random
// acceleration); the threat steers towards it with |acc| <= max_accel and
// |vel| <= max_speed (semi-implicit Euler: vel, then pos), and reflects off
// the arena walls so that its disc stays inside [0, arena]^2.
//
//   PURSUIT    v_des = max_speed towards the UAV's current position.
//   INTERCEPT  v_des = max_speed towards the UAV's position predicted at the
//              interception time T (smallest positive root of
//              |r + v_uav T| = max_speed T), T capped at intercept_max_lead_s;
//              T = cap when no interception is possible.
//   PATROL     max_speed towards a random waypoint anywhere in the arena; a
//              new one (a sudden turn) once within patrol_waypoint_tolerance_m.
//   ERRATIC    a random acceleration of magnitude max_accel in a random
//              direction, redrawn after exponential holds (mean kJinkMeanS).
//   AMBUSH     loiter at kLoiterSpeedFraction x max_speed between random
//              points within kLoiterPointFraction x ambush_loiter_radius_m of
//              the goal (travel at max_speed while outside the loiter radius);
//              once the UAV comes within ambush_trigger_m, dash at it (pursuit
//              at max_speed) until the intent switches.
//
// Intents switch as a Poisson process of mean dwell mean_dwell_s: the next
// switch time is drawn when one happens (no per-step Bernoulli). A switch
// draws a new intent from intent_weights (uniform if empty) excluding the
// current one, unless no other intent has a positive weight.
#ifndef DTD3_COMMON_ENV_THREAT_MOTION_H_
#define DTD3_COMMON_ENV_THREAT_MOTION_H_

#include <array>

#include "common/env/rng.h"
#include "common/env/types.h"
#include "idl/config.pb.h"

namespace dtd3::env {

// Behaviour constants that are not worth a configuration field.
inline constexpr double kJinkMeanS = 1.5;             // ERRATIC mean hold
inline constexpr double kLoiterSpeedFraction = 0.5;   // AMBUSH loiter speed
inline constexpr double kLoiterPointFraction = 0.75;  // AMBUSH loiter disc

// Threat parameters, cached from EnvConfig (cheap to read in the hot loop).
struct ThreatParams {
  double arena_m = 0.0;
  double dt_s = 0.0;
  double radius_m = 0.0;
  double max_speed_mps = 0.0;
  double max_accel_mps2 = 0.0;
  double mean_dwell_s = 0.0;
  double loiter_radius_m = 0.0;
  double trigger_m = 0.0;
  double waypoint_tolerance_m = 0.0;
  double max_lead_s = 0.0;
  std::array<double, kNumIntents> weights{};

  static ThreatParams FromConfig(const config::EnvConfig& config);
};

// What a threat knows of the world at the start of a step (ground truth).
struct ThreatContext {
  Vec2 uav_pos;
  Vec2 uav_vel;
  Vec2 goal;
  double time_s = 0.0;  // episode time at the start of the step
};

// Draws an intent from the weights, excluding `current` when `exclude` is set
// and another intent has a positive weight.
Intent DrawIntent(const ThreatParams& params, Intent current, bool exclude, Rng* rng);

// Makes `intent` the threat's intent and initialises its per-intent state
// (waypoint, trigger, jink timer).
void EnterIntent(const ThreatParams& params, Intent intent, const ThreatContext& ctx, Threat* threat, Rng* rng);

// One step of `dt_s`: intent switches due by ctx.time_s, then steering,
// integration and wall reflection. O(1), no allocation.
void StepThreat(const ThreatParams& params, const ThreatContext& ctx, Threat* threat, Rng* rng);

}  // namespace dtd3::env

#endif  // DTD3_COMMON_ENV_THREAT_MOTION_H_
