// LearnerService: the DDS face of one agent (`dtd3 learner`).
//
//   <ns>/sample_requests (here -> replay)   request_id, batch size; several in flight
//   <ns>/sample_batches  (replay -> here)   keys, IS weights, transitions
//   <ns>/priorities      (here -> replay)   keys, |TD error| (prioritized replay)
//   <ns>/weights         (here -> actors)   every learner.publish_every_updates
//   <ns>/episodes        (actors -> here)   running episode statistics, and
//                                           Agent::OnEpisode (a constrained agent's multiplier)
//   <ns>/status          (here -> monitor)  updates/s, busy fraction, losses, and
//                                           every named metric the agent reports
//
// An episode report with a negative or non-finite cost or return is
// rejected and counted. Rewards are passed to the agent raw (it applies
// agent.reward_scale).
// A batch with the wrong layout hash, dimensions, size, or an unknown
// request id is rejected and counted. Requests unanswered for 30 s are
// re-issued (the replay server restarted). A checkpoint is written
// atomically every learner.checkpoint_every_s and on exit, to
// <run_dir>/checkpoint; the learner resumes from it when it exists.
// Runs in the caller's thread until util::StopRequested() or
// run.budget_updates updates.
#ifndef DTD3_LEARNER_LEARNER_SERVICE_H_
#define DTD3_LEARNER_LEARNER_SERVICE_H_

#include "idl/config.pb.h"

namespace dtd3::metrics {
class Registry;
}

namespace dtd3::learner {

// `metrics` (may be null): receives every status's numbers (--metrics-port).
int RunLearnerService(const config::Config& config, int learner_id, metrics::Registry* metrics = nullptr);

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_LEARNER_SERVICE_H_
