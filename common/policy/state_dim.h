// The policy's state for a configuration: its size and where each part
// sits. The perception switches decide it, not the agent kind, so every
// ablation (filter without predictor, ...) can be configured for any agent:
//   pag_kf off, atrem off: the raw observation, D = env::ObservationDim
//                          values (29 with env.observation PAPER, 34 with
//                          WITH_HEADING_AND_RADII, 72 with EGOCENTRIC);
//   pag_kf on:             D values with the dynamic-obstacle fields taken
//                          from the filters, then kFusedExtraDim (15) more:
//                          5 future positions (10) and their confidences (5);
//   atrem on:              the same D + 15 layout, the future positions
//                          from the predictor (not built yet; validation
//                          rejects it).
// Field by field in docs/PERCEPTION.md. Every role (actor, replay server,
// learner, evaluation) derives the size from PolicyStateDim, so they agree.
#ifndef DTD3_COMMON_POLICY_STATE_DIM_H_
#define DTD3_COMMON_POLICY_STATE_DIM_H_

#include "common/dds/layout.h"
#include "common/env/types.h"
#include "common/env/uav_env.h"
#include "idl/config.pb.h"

namespace dtd3::policy {

inline constexpr int kFuturePositionsDim = 2 * env::kDynamicSlots;                  // 10
inline constexpr int kFutureConfidencesDim = env::kDynamicSlots;                    // 5
inline constexpr int kFusedExtraDim = kFuturePositionsDim + kFutureConfidencesDim;  // 15

struct PolicyStateLayout {
  int obs_dim = env::kObsDim;  // D: the raw observation's size
  // Offsets [kObsDynamic, kObsHeading) (threat positions, nearest threat's
  // velocity and acceleration) and, with EGOCENTRIC, the body-frame threat
  // slots [kObsEgoDynamic, D) come from the PAG-KF estimates.
  bool filtered = false;
  // The 15 future-position values follow the D observation values.
  bool future = false;

  int future_positions_offset() const { return obs_dim; }
  int future_confidences_offset() const { return obs_dim + kFuturePositionsDim; }
  int size() const { return obs_dim + (future ? kFusedExtraDim : 0); }
  bool raw() const { return !filtered && !future; }
};

inline PolicyStateLayout PolicyStateLayoutFor(const config::Config& config) {
  PolicyStateLayout layout;
  layout.obs_dim = env::ObservationDim(config.env());
  layout.filtered = config.perception().pag_kf();
  layout.future = config.perception().pag_kf() || config.perception().atrem();
  return layout;
}

inline int PolicyStateDim(const config::Config& config) { return PolicyStateLayoutFor(config).size(); }

// The transition layout every role of a run derives from its configuration:
// the policy's state, env::kActDim, the n-step return's n and gamma, and the
// teacher block when actor.teacher_fraction > 0.
inline dds::TransitionLayout TransitionLayoutFor(const config::Config& config) {
  dds::TransitionLayout layout{PolicyStateDim(config), env::kActDim, config.agent().n_step(), config.agent().gamma()};
  layout.expert_dim = dds::ExpertDim(config.actor().teacher_fraction() > 0, env::kActDim);
  return layout;
}

}  // namespace dtd3::policy

#endif  // DTD3_COMMON_POLICY_STATE_DIM_H_
