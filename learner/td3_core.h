// Private to learner/: what the TD3-family agents (td3_agent, td3_ee through
// td3_agent, dynamic_td3_agent, ddpg_agent) share, so each agent's file holds
// only its targets, losses and stats.
// Includes <torch/torch.h>; never include it from a header outside learner/'s
// agent .cc files.
//
// Td3Core owns: the actor pi (obs -> act, tanh applied by the users), twin
// critics Q1, Q2 (obs + act -> `critic_outputs` values: 1 for TD3, a task
// and a cost head for Dynamic-TD3) or, for DDPG, the single critic Q1
// (critic2 and critic2_target are then null), their target copies, one FusedAdam for
// the actor and one over both critics, the observation normaliser, the
// private generator (initialisation and target noise), the update count,
// and the per-batch scratch tensors (reallocated only when the batch size
// changes). It writes and reads the checkpoint directory; an agent adds its
// own archive entries through the Save/Load hooks.
// The networks are nn::Network of agent.network (network.h): every call
// passes the normalised input (obs_n, or sa = [obs_n, a]) and the raw rows
// (obs_raw / next_obs_raw), which only the set encoder reads.
//
// Not thread-safe (see agent.h). The read-only calls (Act, CriticValues,
// ActorParameters, Save) are not const because torch modules' forward is
// not; they change nothing.
#ifndef DTD3_LEARNER_TD3_CORE_H_
#define DTD3_LEARNER_TD3_CORE_H_

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/nn/network.h"
#include "common/nn/obs_normalizer.h"
#include "learner/checkpoint.h"
#include "idl/config.pb.h"
#include "learner/agent.h"
#include "learner/fused_adam.h"

namespace dtd3::learner::internal {

// Wraps caller memory as a [n] float tensor without copying (read only).
inline torch::Tensor WrapVector(const float* data, int64_t n) {
  return torch::from_blob(const_cast<float*>(data), {n}, torch::kFloat32);
}

// A vector of doubles (a normaliser's, a multiplier's or a bonus's state)
// as a float64 tensor entry of a checkpoint archive, and back.
inline void WriteDoubles(torch::serialize::OutputArchive& archive, const char* key, const std::vector<double>& v) {
  archive.write(key, torch::tensor(c10::ArrayRef<double>(v), torch::kFloat64));
}
inline std::vector<double> ReadDoubles(torch::serialize::InputArchive& archive, const char* key) {
  torch::Tensor t;
  archive.read(key, t);
  t = t.to(torch::kFloat64).contiguous();
  return std::vector<double>(t.data_ptr<double>(), t.data_ptr<double>() + t.numel());
}

// Writes `archive` to `path` through memory. LibTorch's own file writer
// ends the process when a write fails (on a full disk its destructor throws
// again while the first exception unwinds, and std::terminate follows), so
// the bytes are written here, where a failure is a Status the learner's
// checkpoint loop reports and survives (the previous checkpoint stays).
[[nodiscard]] inline util::Status SaveArchiveTo(torch::serialize::OutputArchive& archive, const std::string& path) {
  std::ostringstream bytes;
  archive.save_to(bytes);
  return WriteTextFile(path, bytes.str());
}

// Turns off weight gradients of a network for a scope (the actor step
// differentiates through critic1 w.r.t. its input only; computing critic1's
// weight gradients there would be wasted work that is zeroed anyway).
class FrozenParameters {
 public:
  explicit FrozenParameters(const std::vector<torch::Tensor>& params) : params_(params) {
    for (const auto& p : params_) p.requires_grad_(false);
  }
  ~FrozenParameters() {
    for (const auto& p : params_) p.requires_grad_(true);
  }
  FrozenParameters(const FrozenParameters&) = delete;
  FrozenParameters& operator=(const FrozenParameters&) = delete;

 private:
  const std::vector<torch::Tensor>& params_;
};

// FusedAdam over a list of parameter tensors, with torch-style zero_grad
// (set_to_none: the next backward then hands its gradient over without a
// fill and an add) and checkpointing.
class ParameterAdam {
 public:
  ParameterAdam(std::vector<torch::Tensor> params, double lr);
  void ZeroGrad();
  void Step();
  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive);

 private:
  std::vector<torch::Tensor> params_;
  FusedAdam adam_;
};

// The kind written into (and expected in) a checkpoint's manifest: the
// config's kind, except "TD3" for DYNAMIC_TD3 with safe_decision off (that
// run is plain TD3, and its checkpoint loads as one).
std::string CheckpointKind(const config::AgentConfig& config);

// DTD3_CHECKs ("<name>: agent.network SET_ENCODER takes ...") that the
// configured set encoder takes obs_dim (every agent checks before it builds
// a network; config::Validate refuses the combination first).
void CheckNetwork(const config::AgentConfig& config, int obs_dim, const char* name);

struct Td3Core {
  // `name` prefixes error messages ("TD3", "Dynamic-TD3"). `critics` is 2
  // (twin critics) or 1 (DDPG). Dims < 1, hidden < 1, policy_delay < 1,
  // critics not in {1, 2}, or a set encoder (agent.network) that does not
  // take obs_dim are DTD3_CHECKs.
  Td3Core(const config::AgentConfig& config, int obs_dim, int act_dim, int critic_outputs, const char* name,
          int critics = 2);

  // DTD3_CHECKs, naming the field, a batch that does not
  // fit (dims, size < 1, a null required array; cost is required iff
  // `needs_cost`).
  void CheckBatch(const Batch& b, bool needs_cost) const;

  // Sizes the scratch for b.size, folds b.obs into the normaliser's
  // statistics (if `update_statistics` and agent.obs_norm), writes the
  // normalised s and s' into obs_n / next_obs_n and wraps the raw ones as
  // obs_raw / next_obs_raw.
  void PrepareBatch(const Batch& b, bool update_statistics);
  // r * agent.reward_scale as a [B] tensor (b's memory itself when the scale is 1).
  torch::Tensor ScaledReward(const Batch& b);
  // c * agent.cost_scale, likewise.
  torch::Tensor ScaledCost(const Batch& b);
  // Fills next_sa = [s', a~] with a~ = clip(pi'(s') + clip(N(0, target_noise),
  // -c, c), -1, 1), the noise drawn from the generator; with `smoothed` false
  // (DDPG) a~ = pi'(s') and no noise is drawn. No autograd.
  const torch::Tensor& TargetInputs(bool smoothed = true);
  // Fills sa = [s, a] (normalised s, the batch's actions).
  const torch::Tensor& OnlineInputs(const Batch& b);

  // True if this update also steps the actor and the targets.
  bool ActorDue() const { return updates % config.policy_delay() == 0; }
  // w_t of agent.bc_weight / bc_decay_updates at the current update count.
  double BcWeight() const;
  // w_t of agent.teacher_bc_weight / teacher_bc_decay_updates.
  double TeacherBcWeight() const;
  // One actor step minimising -mean_j value(Q1(s_j, pi(s_j))) (value: Q1's
  // outputs [B, critic_outputs] -> the actor's objective per item [B]), Q1's
  // weights frozen, plus
  // - the behaviour-cloning term w_t mean|Q1[:, 0]| ||pi(s) - a||^2 when
  //   w_t > 0 (a from sa: call OnlineInputs for this batch first);
  // - the teacher term of agent.teacher_bc_weight (config.proto) over the
  //   items of `b` whose expert action is finite, Q-filtered with the same
  //   `value` at (s, a_e) when agent.teacher_q_filter.
  // Returns the loss; last_bc_mse holds the batch's mean ||pi(s) - a||^2 and
  // last_teacher_* the teacher term's diagnostics (0 without the terms).
  template <typename Value>
  float StepActor(const Value& value, const Batch& b) {
    FrozenParameters frozen(critic1_params);
    const torch::Tensor pi = torch::tanh(actor.forward(obs_n, obs_raw));
    const torch::Tensor q = critic1.forward(torch::cat({obs_n, pi}, 1), obs_raw);
    const torch::Tensor v = value(q);
    torch::Tensor loss = -v.mean();
    last_bc_mse = 0;
    if (const double w = BcWeight(); w > 0) {
      const torch::Tensor mse = (pi - sa.narrow(1, obs_dim, act_dim)).square().sum(1).mean();
      loss = loss + w * q.select(1, 0).abs().mean().detach() * mse;
      last_bc_mse = mse.item<double>();
    }
    last_teacher_labelled = last_teacher_kept = last_teacher_mse = 0;
    if (const double w = TeacherBcWeight(); w > 0 && b.expert_act != nullptr) {
      torch::Tensor mask, expert;
      {
        torch::NoGradGuard no_grad;
        TeacherMask(b, v, value, &mask, &expert);
      }
      const torch::Tensor per_item = (pi - expert).square().sum(1);
      const torch::Tensor mse = (per_item * mask).sum() / static_cast<double>(b.size);
      loss = loss + w * v.abs().mean().detach() * mse;
      const double kept = mask.sum().item<double>();
      last_teacher_mse = kept > 0 ? mse.item<double>() * b.size / kept : 0.0;
    }
    actor_optimizer->ZeroGrad();
    loss.backward();
    actor_optimizer->Step();
    return loss.item<float>();
  }
  // The teacher term's mask [B] (1 = imitate) and the expert actions [B, A]
  // (NaN rows replaced by 0): labelled rows, Q-filtered when configured.
  // `v_pi` is value(Q1(s, pi(s))). Sets last_teacher_labelled / _kept.
  template <typename Value>
  void TeacherMask(const Batch& b, const torch::Tensor& v_pi, const Value& value, torch::Tensor* mask,
                   torch::Tensor* expert) {
    const torch::Tensor raw = nn::WrapRows(b.expert_act, b.size, act_dim);
    const torch::Tensor labelled = raw.isfinite().all(1);
    *expert = torch::where(labelled.unsqueeze(1), raw, torch::zeros_like(raw));
    torch::Tensor keep = labelled;
    if (config.teacher_q_filter()) {
      const torch::Tensor v_e = value(critic1.forward(torch::cat({obs_n, *expert}, 1), obs_raw));
      keep = keep.logical_and(v_e > v_pi.detach());
    }
    *mask = keep.to(torch::kFloat32);
    last_teacher_labelled = labelled.sum().item<double>() / b.size;
    last_teacher_kept = keep.sum().item<double>() / b.size;
  }
  // Adds bc_weight / bc_mse and the teacher_* metrics of the last actor
  // step to `stats` when their terms are on.
  void AddActorMetrics(UpdateStats* stats) const;
  // theta' <- (1 - tau) theta' + tau theta for the actor and the critics.
  void UpdateTargets();

  // Deterministic policy on raw observations [n, obs_dim] -> [n, act_dim].
  void Act(const float* obs, int n, float* actions);
  // Online critics on raw observations: q1, q2 each [n, critic_outputs]
  // (with a single critic q2 receives Q1's values).
  void CriticValues(const float* obs, const float* act, int n, float* q1, float* q2);
  void ActorParameters(std::vector<float>* out);
  uint64_t PolicyLayoutHash();

  // Diagnostics for tests: overwrites one network's parameters ("actor",
  // "critic1", "critic2", "actor_target", "critic1_target",
  // "critic2_target") with a flat vector in nn::FlattenParameters order.
  // An unknown name or a wrong size is a DTD3_CHECK.
  void SetNetworkParameters(const std::string& network, const std::vector<float>& flat);

  // `save_extra` / `load_extra` add and read the agent's own entries in
  // state.pt; torch's c10::Error from them is caught by Save / Load, a
  // state that does not fit is load_extra's returned Status.
  using SaveHook = std::function<void(torch::serialize::OutputArchive&)>;
  using LoadHook = std::function<util::Status(torch::serialize::InputArchive&)>;
  // The checkpoint of checkpoint.h. Errors as in agent.h.
  [[nodiscard]] util::Status Save(const std::string& dir, const SaveHook& save_extra);
  [[nodiscard]] util::Status Load(const std::string& dir, const LoadHook& load_extra);
  // The manifest this agent writes (and expects to read, but for updates).
  CheckpointManifest Manifest();

  const config::AgentConfig config;
  const int obs_dim, act_dim, critic_outputs, critics;
  const std::string name;
  at::Generator generator;
  nn::Network actor, critic1, critic2, actor_target, critic1_target, critic2_target;
  std::vector<torch::Tensor> online_params, target_params;  // matching order, for Polyak
  std::vector<torch::Tensor> critic1_params;
  std::unique_ptr<ParameterAdam> actor_optimizer, critic_optimizer;
  nn::ObsNormalizer normalizer;
  const double gamma_n;  // gamma^n_step: the bootstrap discount of an n-step transition
  int64_t updates = 0;
  double last_bc_mse = 0;
  // The teacher term of the last actor step: fractions of the batch that
  // carry an expert action and that the term imitated, and its mean squared
  // distance over the imitated items.
  double last_teacher_labelled = 0, last_teacher_kept = 0, last_teacher_mse = 0;
  // Scratch, [B, ...].
  torch::Tensor noise, sa, next_sa, obs_n, next_obs_n, scaled_reward, scaled_cost;
  // The batch's raw s and s' (its own memory, wrapped by PrepareBatch; valid
  // during that batch's update only), with the entity features every set
  // encoder of the update shares.
  nn::RawState obs_raw, next_obs_raw;
};

}  // namespace dtd3::learner::internal

#endif  // DTD3_LEARNER_TD3_CORE_H_
