// SacAgent: Soft Actor-Critic (Haarnoja et al. 2018, "SAC: algorithms and
// applications", the version with twin critics and a learned temperature)
// on the project's networks, with input normalisation and n-step targets:
//
//   s, s' normalised by the agent's ObsNormalizer (agent.obs_norm; its
//         statistics are updated from every trained-on batch's s first)
//   pi(.|s): actor y = net(s) [2 A] = (mean, log_std), log_std clamped to
//         [nn::kGaussianLogStdMin, nn::kGaussianLogStdMax] = [-5, 2];
//         a = tanh(mean + exp(log_std) eps), eps ~ N(0, I) (reparameterised),
//         log pi(a|s) = sum_j [log N(eps_j; 0, 1) - log_std_j
//                              - log(1 - tanh(u_j)^2)]   (u = mean + std eps)
//   alpha = exp(log_alpha), read once at the start of each update
//   a'  ~ pi(.|s')  (fresh draws from the agent's generator)
//   y   = k r + gamma^n (1 - terminated) (min_i Q'_i(s', a') - alpha log pi(a'|s'))
//   L_Q = mean_i w_i (Q1(s_i, a_i) - y_i)^2 + mean_i w_i (Q2(s_i, a_i) - y_i)^2
//   every update (agent.policy_delay is ignored):
//     a~ ~ pi(.|s) (fresh draws), critics' weights frozen
//     L_pi    = mean_i [alpha log pi(a~_i|s_i) - min_j Q_j(s_i, a~_i)]
//     L_alpha = -mean_i log_alpha (log pi(a~_i|s_i) + H_target),  H_target = -A
//     theta'_i <- (1 - tau) theta'_i + tau theta_i   for both critics
//   Adam(critic_lr) over both critics, Adam(actor_lr) for the actor, and
//   Adam(kSacAlphaLr) for log_alpha, which starts at log(kSacInitialAlpha).
// (k = agent.reward_scale, n = agent.n_step; the critic step comes first,
// then the actor step against the updated critics, then the temperature.)
//
// The actor and the critics are nn::Network of agent.network (the MLP or
// the set encoder, docs/AGENTS.md "Networks").
// The policy the actors run is nn::PolicyNetwork with the Gaussian head:
// ActorParameters() is the normaliser's statistics followed by the actor's
// parameters (loads bit-exactly), PolicyLayoutHash() is that network's
// LayoutHash, and Act is the deterministic tanh(mean) (evaluation).
// All randomness (initialisation, the a' and a~ draws) comes from a private
// generator seeded with config.seed: same seed + same batches = same run.
//
// Stats: critic_loss, actor_loss (L_pi; actor_updated is always true),
// mean_q (Q1 on the batch's actions), td_errors (mean of the twins' |TD|);
// metrics `alpha` (the temperature this update used), `entropy`
// (-mean log pi(a~|s) of the batch) and `alpha_loss`.
//
// Cost per Update: ~3 critic passes forward and backward, 2 actor passes
// forward (target and online) and 1 backward, 2 critic passes for the actor
// objective; no copies of the batch. Not thread-safe (see agent.h).
#ifndef DTD3_LEARNER_SAC_AGENT_H_
#define DTD3_LEARNER_SAC_AGENT_H_

#include <memory>
#include <string>
#include <vector>

#include "learner/agent.h"

namespace dtd3::learner {

// The temperature's starting value and its Adam step size (the paper's
// single learning rate); see docs/AGENTS.md for why.
inline constexpr double kSacInitialAlpha = 0.2;
inline constexpr double kSacAlphaLr = 3e-4;

class SacAgent final : public Agent {
 public:
  // Dims < 1 or hidden < 1 are a DTD3_CHECK naming the field.
  SacAgent(const config::AgentConfig& config, int obs_dim, int act_dim);
  ~SacAgent() override;

  UpdateStats Update(const Batch& batch) override;
  void Act(const float* obs, int batch, float* actions) const override;
  void ActorParameters(std::vector<float>* out) const override;
  uint64_t PolicyLayoutHash() const override;
  util::Status Save(const std::string& dir) const override;
  util::Status Load(const std::string& dir) override;
  int64_t updates() const override;
  int obs_dim() const override;
  int act_dim() const override;

  // Diagnostics for tests; not part of Agent.
  double alpha() const;
  double target_entropy() const;  // -act_dim
  // Online critics: obs [n, obs_dim], act [n, act_dim] -> q1, q2 [n].
  void QValues(const float* obs, const float* act, int n, float* q1, float* q2) const;
  // The policy's reparameterised sample on raw observations with the
  // caller's normals [n, act_dim]: actions [n, act_dim] and log pi [n].
  void SampleActions(const float* obs, int n, const float* normals, float* actions, float* log_probs) const;
  // The critic targets y [B] that Update would regress to on `batch`. Draws
  // a' from the agent's generator exactly like Update does.
  std::vector<float> ComputeTargets(const Batch& batch);
  // Overwrites the actor ("actor") or a critic ("critic1", "critic2",
  // "critic1_target", "critic2_target") with a flat vector in
  // nn::FlattenParameters order. An unknown name or a wrong size is a
  // DTD3_CHECK.
  void SetNetworkParameters(const std::string& network, const std::vector<float>& flat);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_SAC_AGENT_H_
