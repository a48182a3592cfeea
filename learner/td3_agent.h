// Td3Agent: TD3 (Fujimoto et al. 2018) as the reference PyTorch
// implementation computes it, plus input normalisation and n-step targets:
//
//   s, s' normalised by the agent's ObsNormalizer (agent.obs_norm; its
//         statistics are updated from every trained-on batch's s first)
//   a'  = clip(pi'(s') + clip(N(0, target_noise), -c, c), -1, 1)
//   y   = k r + gamma^n * (1 - terminated) * min(Q1'(s', a'), Q2'(s', a'))
//         (n = agent.n_step; r is then the actor's n-step reward sum;
//         k = agent.reward_scale)
//   L_Q = mean_i w_i (Q1(s_i, a_i) - y_i)^2 + mean_i w_i (Q2(s_i, a_i) - y_i)^2
//   every policy_delay-th update (the 1st, then every policy_delay):
//     L_pi = -mean_i Q1(s_i, pi(s_i))   (not IS-weighted, as in PER-TD3)
//     theta' <- (1 - tau) theta' + tau theta   for actor and both critics
//   Adam(actor_lr) for the actor, one Adam(critic_lr) over both critics.
//
// The networks, optimisers, normalisation and checkpoint are shared with
// the other TD3-family agents (learner/td3_core.h).
// Networks are nn::Network of agent.network: nn::Mlp (obs -> h -> h -> out)
// or the set encoder (docs/AGENTS.md, "Networks"); the actor is the same
// module as nn::PolicyNetwork, and ActorParameters() is the normaliser's
// statistics followed by the actor's parameters, so it loads into
// nn::PolicyNetwork bit-exactly and the actor normalises as the learner does.
// With obs_norm off (and the reward scale at 1, n_step 1) the update is the
// anchor's exactly.
// All randomness (initialisation, target noise) comes from a private
// generator seeded with config.seed: same seed + same batches = same run.
//
// Cost per Update: ~3 MLP passes forward and backward for the critics, plus
// 2 more every policy_delay updates; no copies of the batch (its arrays are
// wrapped in place). Not thread-safe (see agent.h).
#ifndef DTD3_LEARNER_TD3_AGENT_H_
#define DTD3_LEARNER_TD3_AGENT_H_

#include <memory>
#include <string>
#include <vector>

#include "learner/agent.h"

namespace dtd3::learner {

class Td3Agent final : public Agent {
 public:
  // Dims < 1 or invalid hyperparameters are a DTD3_CHECK (config::Validate
  // refuses them first).
  Td3Agent(const config::AgentConfig& config, int obs_dim, int act_dim);
  ~Td3Agent() override;

  UpdateStats Update(const Batch& batch) override;
  void Act(const float* obs, int batch, float* actions) const override;
  void ActorParameters(std::vector<float>* out) const override;
  uint64_t PolicyLayoutHash() const override;
  util::Status Save(const std::string& dir) const override;
  util::Status Load(const std::string& dir) override;
  int64_t updates() const override;
  int obs_dim() const override;
  int act_dim() const override;

  // Diagnostics for tests and evaluation; not part of Agent.
  // Online critics: obs [n, obs_dim], act [n, act_dim] -> q1, q2 [n].
  void QValues(const float* obs, const float* act, int n, float* q1, float* q2) const;
  // The critic targets y [B] that Update would regress to on `batch`. Draws
  // target noise from the agent's generator exactly like Update does.
  std::vector<float> ComputeTargets(const Batch& batch);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_TD3_AGENT_H_
