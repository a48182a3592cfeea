// The name of every value of an observation layout, and of the policy
// state the perception front end adds to it (common/policy/state_dim.h),
// for manifests and for users outside the project (docs/PYTHON.md,
// `dtd3 export`). Names follow the offsets of types.h:
//   uav_pos_x, uav_vel_y, goal_pos_x, goal_dist, goal_dir_x,
//   static0_rel_x, threat4_rel_y, nearest_threat_vel_x, nearest_threat_acc_y,
//   heading_cos, static2_radius, ego_goal_dir_x, ego_vel_y,
//   ego_static1_bearing_x, ego_static1_proximity, ego_threat3_rel_vel_y,
//   and after them, with the fused block: threat0_future_x, threat4_future_confidence.
#ifndef DTD3_COMMON_ENV_OBSERVATION_NAMES_H_
#define DTD3_COMMON_ENV_OBSERVATION_NAMES_H_

#include <string>
#include <vector>

#include "idl/config.pb.h"

namespace dtd3::env {

// ObservationDim(env) names, in order.
std::vector<std::string> ObservationNames(const config::EnvConfig& env);

// ObservationNames(env), then (fused) the 15 values the perception front
// end appends: each threat slot's future position (x, y), then the five
// confidences.
std::vector<std::string> PolicyStateNames(const config::EnvConfig& env, bool fused);

}  // namespace dtd3::env

#endif  // DTD3_COMMON_ENV_OBSERVATION_NAMES_H_
