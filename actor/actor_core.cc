#include "actor/actor_core.h"

#include "common/env/vec_env.h"
#include "common/planners/apf_planner.h"
#include "common/planners/mpc_planner.h"
#include "common/policy/policy_head.h"
#include "common/policy/state_dim.h"

namespace dtd3::actor {

config::ActorConfig ActorCore::WorkerConfig(const config::Config& config, int actor_id) {
  config::ActorConfig a = config.actor();
  a.set_seed(env::MixSeed(a.seed(), static_cast<uint64_t>(actor_id)));
  return a;
}

namespace {

std::unique_ptr<policy::BatchPolicy> MakeWarmupPolicy(const config::Config& config) {
  switch (config.actor().warmup_policy()) {
    case config::ActorConfig::APF:
      return std::make_unique<planners::ApfPlanner>(config.env());
    case config::ActorConfig::MPC:
      return std::make_unique<planners::MpcPlanner>(config.env(), config.mpc());
    case config::ActorConfig::UNIFORM:
      break;
  }
  return nullptr;
}

}  // namespace

ActorCore::ActorCore(const config::Config& config, int actor_id)
    : network(policy::PolicyStateDim(config), env::kActDim, config.agent().hidden(),
              config.actor().seed() + static_cast<uint64_t>(actor_id), policy::PolicyHeadFor(config.agent()),
              policy::NetworkKindFor(config.agent())),
      policy(&network, "actor"),
      front(perception::BuildPerceptionFrontEnd(config, config.actor().num_envs())),
      warmup(MakeWarmupPolicy(config)),
      teacher(config.actor().teacher_fraction() > 0 ? std::make_unique<planners::MpcPlanner>(config.env(), config.mpc())
                                                    : nullptr),
      worker(config.env(), WorkerConfig(config, actor_id), &policy, front.pipeline.get(), config.agent().n_step(),
             config.agent().gamma(), warmup.get(), teacher.get()) {
  worker.set_collision_extra_cost(
      RolloutWorker::CollisionCostToGo(config.agent().collision_cost_horizon(), config.agent().gamma()));
}

}  // namespace dtd3::actor
