// Tests only: a learner checkpoint of the configured agent without a
// cluster, in about a second. The agent (agent.kind, its seed) takes
// `updates` steps on batches of simulator transitions under uniform random
// actions (the raw observation in front of the state, any fused values
// zero), so its weights and observation normaliser are not the initial
// ones; then Save and the policy-input record, as the learner writes them.
// `probe_obs`, if not null, receives the last batch's 64 raw observations.
#ifndef DTD3_LEARNER_TEST_CHECKPOINT_H_
#define DTD3_LEARNER_TEST_CHECKPOINT_H_

#include <string>
#include <vector>

#include "common/util/status.h"
#include "idl/config.pb.h"

namespace dtd3::learner {

inline constexpr int kTestCheckpointBatch = 64;

[[nodiscard]] util::Status WriteTestCheckpoint(const std::string& dir, const config::Config& config, int updates = 20,
                                               std::vector<float>* probe_obs = nullptr);

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_TEST_CHECKPOINT_H_
