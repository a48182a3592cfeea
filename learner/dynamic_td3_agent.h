// DynamicTd3Agent: the paper's constrained agent (its section III.D): TD3
// whose twin critics each carry a task head and a cost head, and whose actor
// trades task value against cost value with a Lagrange multiplier lambda.
//
//   s, s' normalised as in TD3 (agent.obs_norm)
//   a~  = clip(pi'(s') + clip(N(0, target_noise), -c, c), -1, 1)
//   y_task = k r + gamma^n (1 - terminated) min_i Q'task_i(s', a~)
//   y_cost =   c + gamma^n (1 - terminated) max_i Q'cost_i(s', a~)
//            (k = agent.reward_scale; costs are not scaled)
//   L_C = sum_i mean_j w_j (Qtask_i - y_task)^2 + sum_i mean_j w_j (Qcost_i - y_cost)^2
//   every policy_delay-th update (the 1st, then every policy_delay):
//     L_pi = -mean_j [Qtask_1(s_j, pi(s_j)) - lambda Qcost_1(s_j, pi(s_j))]
//     Polyak update of the actor and both critics (tau)
//   lambda: learner/lagrange.h, one step per OnEpisode (agent.lagrange).
//
// Layout: each critic is one MLP trunk with two outputs (column 0 the task
// value, column 1 the cost value), so a Dynamic-TD3 update costs about what
// a TD3 update costs. PER priority (td_errors) is the sum of the task and
// cost heads' mean |TD error| over the twins: an item the cost critic
// predicts badly (a rare costly step) is replayed more. Why these choices:
// docs/AGENTS.md.
//
// Everything else (networks' shape, optimisers, target noise, policy
// transfer, the checkpoint) is TD3's, via learner/td3_core.h; the
// checkpoint adds the multiplier's whole state. Built by MakeAgent for
// DYNAMIC_TD3 with agent.safe_decision on; constructing it directly ignores
// safe_decision. Not thread-safe (see agent.h).
#ifndef DTD3_LEARNER_DYNAMIC_TD3_AGENT_H_
#define DTD3_LEARNER_DYNAMIC_TD3_AGENT_H_

#include <memory>
#include <string>
#include <vector>

#include "learner/agent.h"

namespace dtd3::learner {

class LagrangeMultiplier;

class DynamicTd3Agent final : public Agent {
 public:
  // Dims < 1 or invalid hyperparameters (including agent.lagrange, with the
  // validation's field-path message) are a DTD3_CHECK (config::Validate
  // refuses them first).
  DynamicTd3Agent(const config::AgentConfig& config, int obs_dim, int act_dim);
  ~DynamicTd3Agent() override;

  // batch.cost is required. Metrics: lambda, lagrange_cost (J_c),
  // cost_limit, critic_loss_task, critic_loss_cost, mean_q_cost.
  UpdateStats Update(const Batch& batch) override;
  void OnEpisode(const EpisodeReport& episode) override;
  void Act(const float* obs, int batch, float* actions) const override;
  void ActorParameters(std::vector<float>* out) const override;
  uint64_t PolicyLayoutHash() const override;
  util::Status Save(const std::string& dir) const override;
  util::Status Load(const std::string& dir) override;
  int64_t updates() const override;
  int obs_dim() const override;
  int act_dim() const override;

  // Diagnostics for tests and evaluation; not part of Agent.
  const LagrangeMultiplier& lagrange() const;
  // Online critics: obs [n, obs_dim], act [n, act_dim] -> each [n].
  void QValues(const float* obs, const float* act, int n, float* task1, float* task2, float* cost1, float* cost2) const;
  struct Targets {
    std::vector<float> task, cost;  // [B] each
  };
  // The targets Update would regress to on `batch`; draws target noise from
  // the agent's generator exactly like Update does.
  Targets ComputeTargets(const Batch& batch);
  // Overwrites one network's parameters (see Td3Core::SetNetworkParameters):
  // "actor", "critic1", "critic2" and their "_target"s; a critic's last
  // layer has 2 rows (task, cost).
  void SetNetworkParameters(const std::string& network, const std::vector<float>& flat);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_DYNAMIC_TD3_AGENT_H_
