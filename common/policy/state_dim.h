// The size of the policy's state for a configuration: the raw 29-value
// observation for the baselines, 44 with the Dynamic-TD3 perception front
// end (DESIGN.md section 5). Every role derives it from here so actors,
// replay and learner agree.
#ifndef DTD3_COMMON_POLICY_STATE_DIM_H_
#define DTD3_COMMON_POLICY_STATE_DIM_H_

#include "common/env/types.h"
#include "idl/config.pb.h"

namespace dtd3::policy {

inline constexpr int kFusedStateDim = env::kObsDim + 3 * env::kDynamicSlots;  // 44

inline int PolicyStateDim(const config::Config& config) {
  return config.agent().kind() == config::AgentConfig::DYNAMIC_TD3 ? kFusedStateDim : env::kObsDim;
}

}  // namespace dtd3::policy

#endif  // DTD3_COMMON_POLICY_STATE_DIM_H_
