// ActorCore: the transport-free parts of one actor, built from the
// configuration: its policy network and the batch policy over it, the
// perception front end, the warm-up planner, the MPC teacher, and the
// rollout worker that runs the environment copies through them. The
// ActorService (actor_service.h) binds a core to DDS; a test or another
// program can build one, change it, and hand it over.
#ifndef DTD3_ACTOR_ACTOR_CORE_H_
#define DTD3_ACTOR_ACTOR_CORE_H_

#include <memory>

#include "actor/rollout_worker.h"
#include "common/nn/policy.h"
#include "common/perception/front_end.h"
#include "common/policy/batch_policy.h"
#include "common/policy/network_policy.h"
#include "idl/config.pb.h"

namespace dtd3::actor {

// Not movable: the worker and the policy point into it.
struct ActorCore {
  ActorCore(const config::Config& config, int actor_id);
  ActorCore(const ActorCore&) = delete;
  ActorCore& operator=(const ActorCore&) = delete;

  // actor.seed mixed with the actor id, as the worker and the ATREM
  // collector use it.
  static config::ActorConfig WorkerConfig(const config::Config& config, int actor_id);

  nn::PolicyNetwork network;
  policy::NetworkPolicy policy;
  // The perception front end (identity with both switches off); the warm-up
  // planner bypasses it and acts on the raw observations.
  perception::PerceptionFrontEnd front;
  std::unique_ptr<policy::BatchPolicy> warmup;   // null: uniform random warm-up actions
  std::unique_ptr<policy::BatchPolicy> teacher;  // the MPC labelling copies (actor.teacher_fraction), or null
  RolloutWorker worker;
};

}  // namespace dtd3::actor

#endif  // DTD3_ACTOR_ACTOR_CORE_H_
