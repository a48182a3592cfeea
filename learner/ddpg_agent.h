// DdpgAgent: DDPG (Lillicrap et al. 2016) with the project's networks, input
// normalisation and n-step targets — the paper's weakest baseline:
//
//   s, s' normalised by the agent's ObsNormalizer (as TD3)
//   y   = k r + gamma^n * (1 - terminated) * Q'(s', pi'(s'))
//         (one critic, deterministic target action: no smoothing noise)
//   L_Q = mean_i w_i (Q(s_i, a_i) - y_i)^2
//   every update:
//     L_pi = -mean_i Q(s_i, pi(s_i))
//     theta' <- (1 - tau) theta' + tau theta   for actor and critic
//   Adam(actor_lr) for the actor, Adam(critic_lr) for the critic.
//
// agent.policy_delay, target_noise and target_noise_clip are ignored (they
// are TD3's additions). Exploration is the actors' Gaussian noise, as for
// TD3. The original paper's Ornstein-Uhlenbeck noise, batch norm and critic
// weight decay are not used (TD3's authors' "our DDPG" reading).
//
// Shares networks, optimisers, normalisation and checkpoint with the
// TD3 family (learner/td3_core.h); the flat actor vector loads into
// nn::PolicyNetwork bit-exactly. Cost per Update: 2 critic passes forward
// and one backward, plus the actor step; about 0.6 of a TD3 update's work
// at every-update actor steps. Not thread-safe (see agent.h).
#ifndef DTD3_LEARNER_DDPG_AGENT_H_
#define DTD3_LEARNER_DDPG_AGENT_H_

#include <memory>
#include <string>
#include <vector>

#include "learner/agent.h"

namespace dtd3::learner {

class DdpgAgent final : public Agent {
 public:
  // Dims < 1 or invalid hyperparameters are a DTD3_CHECK (config::Validate
  // refuses them first).
  DdpgAgent(const config::AgentConfig& config, int obs_dim, int act_dim);
  ~DdpgAgent() override;

  UpdateStats Update(const Batch& batch) override;
  void Act(const float* obs, int batch, float* actions) const override;
  void ActorParameters(std::vector<float>* out) const override;
  uint64_t PolicyLayoutHash() const override;
  util::Status Save(const std::string& dir) const override;
  util::Status Load(const std::string& dir) override;
  int64_t updates() const override;
  int obs_dim() const override;
  int act_dim() const override;

  // Diagnostics for tests: the online critic Q(s, a) [n], and the targets
  // y [B] that Update would regress to on `batch`.
  void QValues(const float* obs, const float* act, int n, float* q) const;
  std::vector<float> ComputeTargets(const Batch& batch);
  // Overwrites one network ("actor", "critic1", "actor_target",
  // "critic1_target") with a flat vector (nn::FlattenParameters order).
  void SetNetworkParameters(const std::string& network, const std::vector<float>& flat);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_DDPG_AGENT_H_
