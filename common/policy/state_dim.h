// The size of the policy's state for a configuration: the raw observation
// for the baselines (29 values, or 34 with env.observation
// WITH_HEADING_AND_RADII), 15 more with the Dynamic-TD3 perception front end
// (fused future positions and confidences; docs/ARCHITECTURE.md). Every role derives it from here so actors,
// replay and learner agree.
#ifndef DTD3_COMMON_POLICY_STATE_DIM_H_
#define DTD3_COMMON_POLICY_STATE_DIM_H_

#include "common/env/types.h"
#include "common/env/uav_env.h"
#include "idl/config.pb.h"

namespace dtd3::policy {

inline constexpr int kFusedExtraDim = 3 * env::kDynamicSlots;  // 15

inline int PolicyStateDim(const config::Config& config) {
  const int obs = env::ObservationDim(config.env());
  return config.agent().kind() == config::AgentConfig::DYNAMIC_TD3 ? obs + kFusedExtraDim : obs;
}

}  // namespace dtd3::policy

#endif  // DTD3_COMMON_POLICY_STATE_DIM_H_
