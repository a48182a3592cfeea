// ActorService: the DDS face of one rollout worker (`dtd3 actor`).
//
//   <ns>/weights      (learner -> here)  applied between ticks, never mid-batch
//   <ns>/transitions  (here -> replay)   batches of actor.batch_transitions
//   <ns>/episodes     (here -> learner)  one EpisodeReport per finished episode
//   <ns>/status       (here -> monitor)  env steps/s, episodes, version, lag
//
// Weights with a wrong layout hash, wrong size or non-finite values are
// rejected (counted, warned) and the old weights kept. Until the first
// weights arrive the actor acts with its own seeded initial network
// (policy version 0), after warm-up random actions.
// Runs in the caller's thread until util::StopRequested() or, if
// `max_env_steps` > 0, until that many env steps are done.
#ifndef DTD3_ACTOR_ACTOR_SERVICE_H_
#define DTD3_ACTOR_ACTOR_SERVICE_H_

#include <cstdint>

#include "idl/config.pb.h"

namespace dtd3::metrics {
class Registry;
}

namespace dtd3::actor {

// `metrics` (may be null): receives every status's numbers (--metrics-port).
int RunActorService(const config::Config& config, int actor_id, int64_t max_env_steps,
                    metrics::Registry* metrics = nullptr);

}  // namespace dtd3::actor

#endif  // DTD3_ACTOR_ACTOR_SERVICE_H_
