// Plain value types shared by the simulator, the observation builder, the
// perception front end and the renderer. No behaviour here.
#ifndef DTD3_COMMON_ENV_TYPES_H_
#define DTD3_COMMON_ENV_TYPES_H_

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace dtd3::env {

// The paper's observation: 29 values.
inline constexpr int kObsDim = 29;
inline constexpr int kActDim = 2;
inline constexpr int kStaticSlots = 3;
inline constexpr int kDynamicSlots = 5;

// Offsets into the 29-value observation.
inline constexpr int kObsUavPos = 0;          // 2, / arena
inline constexpr int kObsUavVel = 2;          // 2, / v_max
inline constexpr int kObsGoalPos = 4;         // 2, / arena
inline constexpr int kObsGoalDist = 6;        // 1, / arena
inline constexpr int kObsGoalDir = 7;         // 2, unit vector
inline constexpr int kObsStatic = 9;          // 3 x 2, relative, / arena
inline constexpr int kObsDynamic = 15;        // 5 x 2, relative, / arena
inline constexpr int kObsNearestVelAcc = 25;  // vx, vy / v_max; ax, ay / u_max
// env.observation WITH_HEADING_AND_RADII appends, after the paper's 29:
inline constexpr int kObsHeading = 29;       // 2, cos and sin of the UAV's heading
inline constexpr int kObsStaticRadius = 31;  // 3, / arena, in static-slot order (0 = empty)
inline constexpr int kObsDimWithHeadingAndRadii = 34;
// env.observation EGOCENTRIC appends, after those 34, the scene as the UAV
// sees it: directions in its body frame (x along the heading, y to its left)
// and nearness as a proximity exp(-gap / kEgoProximityScaleM), 1 at contact,
// 0 for an empty slot (docs/TRAINING.md):
inline constexpr int kObsEgoGoalDir = 34;     // 2, unit vector to the goal
inline constexpr int kObsEgoVel = 36;         // 2, the UAV's velocity / v_max
inline constexpr int kObsEgoStatic = 38;      // 3 x kEgoStaticStride: unit bearing (2), proximity of the surface
inline constexpr int kEgoStaticStride = 3;
inline constexpr int kObsEgoDynamic = 47;     // 5 x kEgoDynamicStride: unit bearing (2), proximity of the
inline constexpr int kEgoDynamicStride = 5;   //   threat's surface, its velocity minus the UAV's / v_max (2)
inline constexpr int kObsDimEgocentric = 72;
inline constexpr double kEgoProximityScaleM = 10.0;
inline constexpr int kMaxObsDim = kObsDimEgocentric;

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};
inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double Norm(Vec2 a) { return std::hypot(a.x, a.y); }

enum class Intent : int {
  kPursuit = 0,
  kIntercept = 1,
  kPatrol = 2,
  kErratic = 3,
  kAmbush = 4,
};
inline constexpr int kNumIntents = 5;
const char* IntentName(Intent intent);

// Why an episode ended. kRunning while it goes on.
enum class Outcome : int {
  kRunning = 0,
  kGoal = 1,
  kCollision = 2,
  kOutOfBounds = 3,
  kTimeout = 4,  // truncated at the step limit
};
const char* OutcomeName(Outcome outcome);

// Ground-truth UAV state (paper eq. 1).
struct UavState {
  Vec2 pos;
  double speed_mps = 0.0;
  double heading_rad = 0.0;
};

struct StaticObstacle {
  Vec2 pos;
  double radius_m = 0.0;
};

// Ground-truth threat state.
struct Threat {
  int track_id = 0;  // stable for the episode
  Vec2 pos;
  Vec2 vel;
  Vec2 acc;  // acceleration applied in the last step, |acc| <= max_accel
  double radius_m = 0.0;
  Intent intent = Intent::kPursuit;
  double next_switch_s = 0.0;  // episode time of the next intent switch
  Vec2 waypoint;               // PATROL target; AMBUSH loiter point
  bool triggered = false;      // AMBUSH has started its dash
  Vec2 jink_acc;               // ERRATIC: acceleration held until next_jink_s
  double next_jink_s = 0.0;    // ERRATIC: episode time of the next jink
};

// What the sensor reports this step (noisy unless noise is OFF).
struct TrackReport {
  int track_id = 0;
  Vec2 pos;              // reported position (may be an outlier)
  bool outlier = false;  // ground truth, for tests and analysis only
};

struct SensorFrame {
  Vec2 uav_pos;
  Vec2 uav_vel;
  double uav_heading_rad = 0.0;     // the UAV's own heading (exact)
  std::vector<Vec2> static_pos;     // one per static obstacle, noisy
  std::vector<double> static_radius_m;  // one per static obstacle, exact (map knowledge)
  std::vector<TrackReport> tracks;  // one per threat, noisy
  bool storm = false;               // current noise regime (ground truth)
};

struct StepResult {
  float reward = 0.0f;
  float cost = 0.0f;
  bool terminated = false;  // goal, collision, out of bounds: no bootstrap
  bool truncated = false;   // step limit: bootstrap
  Outcome outcome = Outcome::kRunning;
};

// Per-episode metrics, defined once here for every report.
struct EpisodeMetrics {
  Outcome outcome = Outcome::kRunning;
  int steps = 0;
  double flight_time_s = 0.0;   // steps x dt
  double trajectory_m = 0.0;    // sum |p(t+1) - p(t)|
  double energy = 0.0;          // sum (a_u^2 + a_w^2) x dt, normalised actions
  double episode_cost = 0.0;    // undiscounted
  double episode_return = 0.0;  // undiscounted
  double min_gap_m = 0.0;       // min over steps of distance minus both radii
};

}  // namespace dtd3::env

#endif  // DTD3_COMMON_ENV_TYPES_H_
