// Small factories shared by the simulator's tests (not part of dtd3_env).
#ifndef DTD3_COMMON_ENV_ENV_TEST_UTIL_H_
#define DTD3_COMMON_ENV_ENV_TEST_UTIL_H_

#include "common/env/types.h"
#include "common/env/uav_env.h"
#include "idl/config.pb.h"

namespace dtd3::env::testing {

// An arena with the given obstacle counts, noise OFF, no intent switching.
inline config::EnvConfig ArenaConfig(int static_obstacles, int dynamic_obstacles) {
  config::EnvConfig c;
  c.set_static_obstacles(static_obstacles);
  c.set_dynamic_obstacles(dynamic_obstacles);
  c.mutable_sensor()->set_noise(config::SensorConfig::OFF);
  c.set_observation(config::EnvConfig::PAPER);  // the tests spell out the paper's 29 values
  c.mutable_threat()->set_mean_dwell_s(1e12);
  return c;
}

// Places the UAV (and goal) by hand after Reset; rebuilds `obs`.
inline void PlaceUav(UavEnv* env, Vec2 pos, double speed, double heading, Vec2 goal, float* obs) {
  UavState& u = env->mutable_uav();
  u.pos = pos;
  u.speed_mps = speed;
  u.heading_rad = heading;
  env->set_goal(goal);
  env->RefreshObservation(obs);
}

// A threat at rest at `pos` with `intent` that never switches.
inline Threat MakeThreat(int track_id, Vec2 pos, Intent intent, double radius = 1.5) {
  Threat t;
  t.track_id = track_id;
  t.pos = pos;
  t.radius_m = radius;
  t.intent = intent;
  t.next_switch_s = 1e12;
  return t;
}

}  // namespace dtd3::env::testing

#endif  // DTD3_COMMON_ENV_ENV_TEST_UTIL_H_
