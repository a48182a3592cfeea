// The TD3 update and its diagnostics; the networks, optimisers,
// normalisation and checkpoint archive are the shared Td3Core.
#include "learner/td3_agent.h"

#include <torch/torch.h>

#include <stdexcept>
#include <string>

#include "idl/config.pb.h"
#include "learner/td3_core.h"

namespace dtd3::learner {

using internal::WrapVector;

struct Td3Agent::Impl {
  Impl(const config::AgentConfig& cfg, int obs, int act) : core(cfg, obs, act, /*critic_outputs=*/1, "TD3") {}

  // y = r + gamma^n (1 - terminated) min_i Q_i'(s', clip(pi'(s') + eps, -1, 1)),
  // on normalised states; r is the (scaled) n-step reward the actor sent.
  torch::Tensor Targets(const Batch& b) {
    const torch::Tensor& next_sa = core.TargetInputs();
    torch::NoGradGuard no_grad;
    torch::Tensor next_q =
        torch::min(core.critic1_target->forward(next_sa), core.critic2_target->forward(next_sa)).view(-1);
    return next_q.mul_(1.0 - WrapVector(b.terminated, b.size)).mul_(core.gamma_n).add_(core.ScaledReward(b));
  }

  UpdateStats Update(const Batch& b) {
    core.CheckBatch(b, /*needs_cost=*/false);
    const int64_t n = b.size;
    core.PrepareBatch(b, /*update_statistics=*/true);
    const torch::Tensor y = Targets(b);

    UpdateStats stats;
    {
      const torch::Tensor& sa = core.OnlineInputs(b);
      const torch::Tensor q1 = core.critic1->forward(sa).view(-1);
      const torch::Tensor q2 = core.critic2->forward(sa).view(-1);
      const torch::Tensor d1 = q1 - y;
      const torch::Tensor d2 = q2 - y;
      torch::Tensor loss;
      if (b.is_weights) {
        const torch::Tensor w = WrapVector(b.is_weights, n);
        loss = (w * d1.square()).mean() + (w * d2.square()).mean();
      } else {
        loss = d1.square().mean() + d2.square().mean();
      }
      core.critic_optimizer->ZeroGrad();
      loss.backward();
      core.critic_optimizer->Step();

      torch::NoGradGuard no_grad;
      stats.critic_loss = loss.item<float>();
      stats.mean_q = q1.mean().item<float>();
      stats.td_errors.resize(static_cast<size_t>(n));
      torch::Tensor td = WrapVector(stats.td_errors.data(), n);
      torch::add_out(td, d1.abs(), d2.abs()).mul_(0.5);
    }

    if (core.ActorDue()) {
      stats.actor_loss = core.StepActor([](const torch::Tensor& q1) { return -q1.mean(); });
      stats.actor_updated = true;
      core.UpdateTargets();
    }
    ++core.updates;
    return stats;
  }

  internal::Td3Core core;
};

Td3Agent::Td3Agent(const config::AgentConfig& config, int obs_dim, int act_dim)
    : impl_(std::make_unique<Impl>(config, obs_dim, act_dim)) {}

Td3Agent::~Td3Agent() = default;

UpdateStats Td3Agent::Update(const Batch& batch) { return impl_->Update(batch); }

void Td3Agent::Act(const float* obs, int batch, float* actions) const { impl_->core.Act(obs, batch, actions); }

void Td3Agent::QValues(const float* obs, const float* act, int n, float* q1, float* q2) const {
  impl_->core.CriticValues(obs, act, n, q1, q2);
}

std::vector<float> Td3Agent::ComputeTargets(const Batch& batch) {
  impl_->core.CheckBatch(batch, /*needs_cost=*/false);
  impl_->core.PrepareBatch(batch, /*update_statistics=*/false);
  const torch::Tensor y = impl_->Targets(batch);
  return std::vector<float>(y.data_ptr<float>(), y.data_ptr<float>() + batch.size);
}

void Td3Agent::ActorParameters(std::vector<float>* out) const { impl_->core.ActorParameters(out); }
uint64_t Td3Agent::PolicyLayoutHash() const { return impl_->core.PolicyLayoutHash(); }
void Td3Agent::Save(const std::string& dir) const { impl_->core.Save(dir, nullptr); }
void Td3Agent::Load(const std::string& dir) { impl_->core.Load(dir, nullptr); }
int64_t Td3Agent::updates() const { return impl_->core.updates; }
int Td3Agent::obs_dim() const { return impl_->core.obs_dim; }
int Td3Agent::act_dim() const { return impl_->core.act_dim; }

}  // namespace dtd3::learner
