// The DDPG update; the networks, optimisers, normalisation and checkpoint
// archive are the shared Td3Core with a single critic.
#include "learner/ddpg_agent.h"

#include <torch/torch.h>

#include <string>
#include <vector>

#include "idl/config.pb.h"
#include "learner/td3_core.h"

namespace dtd3::learner {

using internal::WrapVector;

struct DdpgAgent::Impl {
  Impl(const config::AgentConfig& cfg, int obs, int act)
      : core(cfg, obs, act, /*critic_outputs=*/1, "DDPG", /*critics=*/1) {}

  // y = k r + gamma^n (1 - terminated) Q'(s', pi'(s')).
  torch::Tensor Targets(const Batch& b) {
    const torch::Tensor& next_sa = core.TargetInputs(/*smoothed=*/false);
    torch::NoGradGuard no_grad;
    torch::Tensor next_q = core.critic1_target.forward(next_sa, core.next_obs_raw).view(-1);
    return next_q.mul_(1.0 - WrapVector(b.terminated, b.size)).mul_(core.gamma_n).add_(core.ScaledReward(b));
  }

  UpdateStats Update(const Batch& b) {
    core.CheckBatch(b, /*needs_cost=*/false);
    const int64_t n = b.size;
    core.PrepareBatch(b, /*update_statistics=*/true);
    const torch::Tensor y = Targets(b);

    UpdateStats stats;
    {
      const torch::Tensor q = core.critic1.forward(core.OnlineInputs(b), core.obs_raw).view(-1);
      const torch::Tensor d = q - y;
      const torch::Tensor loss = b.is_weights ? (WrapVector(b.is_weights, n) * d.square()).mean() : d.square().mean();
      core.critic_optimizer->ZeroGrad();
      loss.backward();
      core.critic_optimizer->Step();

      torch::NoGradGuard no_grad;
      stats.critic_loss = loss.item<float>();
      stats.mean_q = q.mean().item<float>();
      stats.td_errors.resize(static_cast<size_t>(n));
      torch::Tensor td = WrapVector(stats.td_errors.data(), n);
      torch::abs_out(td, d);
    }
    stats.actor_loss = core.StepActor([](const torch::Tensor& q1) { return q1.select(1, 0); }, b);
    stats.actor_updated = true;
    core.UpdateTargets();
    core.AddActorMetrics(&stats);
    ++core.updates;
    return stats;
  }

  internal::Td3Core core;
};

DdpgAgent::DdpgAgent(const config::AgentConfig& config, int obs_dim, int act_dim)
    : impl_(std::make_unique<Impl>(config, obs_dim, act_dim)) {}

DdpgAgent::~DdpgAgent() = default;

UpdateStats DdpgAgent::Update(const Batch& batch) { return impl_->Update(batch); }

void DdpgAgent::Act(const float* obs, int batch, float* actions) const { impl_->core.Act(obs, batch, actions); }

void DdpgAgent::QValues(const float* obs, const float* act, int n, float* q) const {
  std::vector<float> unused(static_cast<size_t>(n > 0 ? n : 0));
  impl_->core.CriticValues(obs, act, n, q, unused.data());
}

std::vector<float> DdpgAgent::ComputeTargets(const Batch& batch) {
  impl_->core.CheckBatch(batch, /*needs_cost=*/false);
  impl_->core.PrepareBatch(batch, /*update_statistics=*/false);
  const torch::Tensor y = impl_->Targets(batch);
  return std::vector<float>(y.data_ptr<float>(), y.data_ptr<float>() + batch.size);
}

void DdpgAgent::SetNetworkParameters(const std::string& network, const std::vector<float>& flat) {
  impl_->core.SetNetworkParameters(network, flat);
}

void DdpgAgent::ActorParameters(std::vector<float>* out) const { impl_->core.ActorParameters(out); }
uint64_t DdpgAgent::PolicyLayoutHash() const { return impl_->core.PolicyLayoutHash(); }
util::Status DdpgAgent::Save(const std::string& dir) const { return impl_->core.Save(dir, nullptr); }
util::Status DdpgAgent::Load(const std::string& dir) { return impl_->core.Load(dir, nullptr); }
int64_t DdpgAgent::updates() const { return impl_->core.updates; }
int DdpgAgent::obs_dim() const { return impl_->core.obs_dim; }
int DdpgAgent::act_dim() const { return impl_->core.act_dim; }

}  // namespace dtd3::learner
