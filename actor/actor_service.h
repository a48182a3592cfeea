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
// Runs in the caller's thread until stopped or, if `max_env_steps` > 0,
// until that many env steps are done. A public class (ActorService, below),
// so tests and other programs build it from their own parts and run it
// in-process (actor_service_test.cc).
#ifndef DTD3_ACTOR_ACTOR_SERVICE_H_
#define DTD3_ACTOR_ACTOR_SERVICE_H_

#include <cstdint>
#include <memory>

#include "common/util/stop_token.h"
#include "idl/config.pb.h"

namespace dtd3::metrics {
class Registry;
}
namespace dtd3::dds {
class DdsContext;
}

namespace dtd3::actor {

struct ActorCore;  // actor_core.h

// What the service has done so far (as of its last status report, every run.status_period_s).
struct ActorCounters {
  uint64_t incarnation = 0;  // this actor's, random per start
  int64_t env_steps = 0;
  int64_t episodes = 0;
  int64_t transitions_sent = 0;
  uint64_t batches_sent = 0;  // = the next batch's seq_no
  // The running policy's bundle version (0, 0 until the first is applied).
  uint64_t policy_incarnation = 0;
  uint64_t policy_version = 0;
  uint64_t weights_applied = 0;
  uint64_t weights_rejected = 0;       // another learner id, or content that does not fit
  uint64_t weights_dropped = 0;        // of an earlier learner incarnation
  uint64_t weights_bad_signature = 0;  // not signed with the run's key (also in weights_rejected)
  double credit_wait_s = 0;            // time held back by the replay server's insert credits
  uint64_t credits_refused = 0;        // credits of a second writer while the replay server's is live
};

// One actor, built from its parts:
//   `core`  its policy, front end and rollout worker (ActorCore);
//   `dds`   the participant its topics open on (not owned; outlives it);
//   `stop`  ends Run, as does the process-wide stop (SIGINT/SIGTERM).
// `metrics` (may be null) receives every status's numbers (--metrics-port).
class ActorService {
 public:
  ActorService(const config::Config& config, int actor_id, std::unique_ptr<ActorCore> core, dds::DdsContext* dds,
               util::StopToken stop, metrics::Registry* metrics = nullptr);
  ~ActorService();
  ActorService(const ActorService&) = delete;
  ActorService& operator=(const ActorService&) = delete;

  // Steps until stopped or, if `max_env_steps` > 0, that many env steps;
  // flushes what it holds. Returns 0. Call once.
  int Run(int64_t max_env_steps = 0);
  // Safe from any thread, while Run runs or after.
  ActorCounters Counters() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

// `dtd3 actor`: the service on its own participant.
int RunActorService(const config::Config& config, int actor_id, int64_t max_env_steps,
                    metrics::Registry* metrics = nullptr);

}  // namespace dtd3::actor

#endif  // DTD3_ACTOR_ACTOR_SERVICE_H_
