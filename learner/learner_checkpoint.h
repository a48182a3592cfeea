// What one learner keeps in its run's checkpoint, <run.run_dir>/checkpoint
// (the format: learner/checkpoint.h): the agent's state, the record of what
// its policy's input means (common/config/policy_input.h), the online
// ATREM model with its step count, and numbered copies of the newest
// learner.checkpoints_kept (learner/checkpoint_copies.h). Transport-free:
// the LearnerService (learner_service.h) resumes from it at start and saves
// it every learner.checkpoint_every_s and on exit.
#ifndef DTD3_LEARNER_LEARNER_CHECKPOINT_H_
#define DTD3_LEARNER_LEARNER_CHECKPOINT_H_

#include <memory>
#include <string>

#include "common/util/status.h"
#include "common/util/status_or.h"
#include "idl/config.pb.h"

namespace dtd3::learner {

class Agent;
class AtremOnline;

// <run.run_dir>/checkpoint.
std::string LearnerCheckpointDir(const config::Config& config);

// Loads the run's checkpoint into `agent` when there is one: true if it
// resumed, false for a fresh run. An error when the checkpoint is there but
// does not load (corrupt: DATA_LOSS; another agent's: FAILED_PRECONDITION):
// training from scratch over it would lose it. Throws config::ConfigError
// when it was trained on other policy-input settings (a same-size state
// from the other front end, say), naming the setting and both values.
[[nodiscard]] util::StatusOr<bool> ResumeLearner(const config::Config& config, Agent* agent);

// The online ATREM trainer (perception.online.train): from the checkpoint's
// model and step count when the run has one (the bundle it last published),
// else from perception.atrem_init, else from its seed. An error when a
// model does not load.
[[nodiscard]] util::StatusOr<std::unique_ptr<AtremOnline>> StartOnlineAtrem(const config::Config& config);

// Writes the checkpoint (each part replaced atomically, learner/checkpoint.h),
// then its numbered copy, and prunes the copies to learner.checkpoints_kept.
// `atrem` may be null (no online ATREM). An error names the part that
// failed; what was written before it stays.
[[nodiscard]] util::Status SaveLearnerCheckpoint(const config::Config& config, const Agent& agent,
                                                 const AtremOnline* atrem);

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_LEARNER_CHECKPOINT_H_
