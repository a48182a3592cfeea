// The Dynamic-TD3 update, its diagnostics and the multiplier's checkpoint
// entry; the networks, optimisers, normalisation and checkpoint archive are
// the shared Td3Core.
#include "learner/dynamic_td3_agent.h"

#include <torch/torch.h>

#include <stdexcept>
#include <string>

#include "idl/config.pb.h"
#include "learner/lagrange.h"
#include "learner/td3_core.h"

namespace dtd3::learner {

using internal::WrapVector;

namespace {
constexpr int kTask = 0, kCost = 1;  // critic output columns
constexpr char kLagrangeKey[] = "lagrange_state";
}  // namespace

struct DynamicTd3Agent::Impl {
  Impl(const config::AgentConfig& cfg, int obs, int act)
      : core(cfg, obs, act, /*critic_outputs=*/2, "Dynamic-TD3"), lagrange(cfg.lagrange()) {}

  // [B, 2]: column 0 y_task = k r + gamma^n (1 - d) min_i Q'task_i,
  // column 1 y_cost = c + gamma^n (1 - d) max_i Q'cost_i, at the smoothed
  // target action.
  torch::Tensor Targets(const Batch& b) {
    const torch::Tensor& next_sa = core.TargetInputs();
    torch::NoGradGuard no_grad;
    const torch::Tensor t1 = core.critic1_target.forward(next_sa, core.next_obs_raw);
    const torch::Tensor t2 = core.critic2_target.forward(next_sa, core.next_obs_raw);
    const torch::Tensor bootstrap = (1.0 - WrapVector(b.terminated, b.size)).mul_(core.gamma_n);
    torch::Tensor task = torch::min(t1.select(1, kTask), t2.select(1, kTask)).mul_(bootstrap);
    torch::Tensor cost = torch::max(t1.select(1, kCost), t2.select(1, kCost)).mul_(bootstrap);
    task.add_(core.ScaledReward(b));
    cost.add_(core.ScaledCost(b));
    return torch::stack({task, cost}, 1);
  }

  UpdateStats Update(const Batch& b) {
    core.CheckBatch(b, /*needs_cost=*/true);
    const int64_t n = b.size;
    core.PrepareBatch(b, /*update_statistics=*/true);
    const torch::Tensor y = Targets(b);

    UpdateStats stats;
    {
      const torch::Tensor& sa = core.OnlineInputs(b);
      const torch::Tensor q1 = core.critic1.forward(sa, core.obs_raw);  // [B, 2]
      const torch::Tensor q2 = core.critic2.forward(sa, core.obs_raw);
      const torch::Tensor d1 = q1 - y;
      const torch::Tensor d2 = q2 - y;
      // Per head: mean_j w_j d1^2 + mean_j w_j d2^2, so [L_task, L_cost].
      torch::Tensor head_loss;
      if (b.is_weights) {
        const torch::Tensor w = WrapVector(b.is_weights, n).unsqueeze(1);
        head_loss = (w * d1.square()).mean(0) + (w * d2.square()).mean(0);
      } else {
        head_loss = d1.square().mean(0) + d2.square().mean(0);
      }
      const torch::Tensor loss = head_loss.sum();
      core.critic_optimizer->ZeroGrad();
      loss.backward();
      core.critic_optimizer->Step();

      torch::NoGradGuard no_grad;
      stats.critic_loss = loss.item<float>();
      const torch::Tensor q1_means = q1.mean(0);
      stats.mean_q = q1_means[kTask].item<float>();
      stats.td_errors.resize(static_cast<size_t>(n));
      torch::Tensor td = WrapVector(stats.td_errors.data(), n);
      torch::sum_out(td, d1.abs().add_(d2.abs()), {1}).mul_(0.5);
      stats.metrics.Add("critic_loss_task", head_loss[kTask].item<double>());
      stats.metrics.Add("critic_loss_cost", head_loss[kCost].item<double>());
      stats.metrics.Add("mean_q_cost", q1_means[kCost].item<double>());
    }

    if (core.ActorDue()) {
      const double lambda = lagrange.lambda();
      // (Qtask - lambda Qcost) / (1 + lambda) by default (docs/AGENTS.md).
      const double norm = core.config.lagrange().normalize_actor_loss() ? 1.0 / (1.0 + lambda) : 1.0;
      stats.actor_loss = core.StepActor(
          [lambda, norm](const torch::Tensor& q1) {
            return (q1.select(1, kTask) - lambda * q1.select(1, kCost)).mul(norm);
          },
          b);
      stats.actor_updated = true;
      core.UpdateTargets();
      core.AddActorMetrics(&stats);
    }
    ++core.updates;
    stats.metrics.Add("lambda", lagrange.lambda());
    stats.metrics.Add("lagrange_cost", lagrange.windowed_cost());
    stats.metrics.Add("cost_limit", lagrange.cost_limit());
    return stats;
  }

  void SaveLagrange(torch::serialize::OutputArchive& archive) const {
    internal::WriteDoubles(archive, kLagrangeKey, lagrange.State());
  }

  util::Status LoadLagrange(torch::serialize::InputArchive& archive) {
    return lagrange.SetState(internal::ReadDoubles(archive, kLagrangeKey));
  }

  internal::Td3Core core;
  LagrangeMultiplier lagrange;
};

DynamicTd3Agent::DynamicTd3Agent(const config::AgentConfig& config, int obs_dim, int act_dim)
    : impl_(std::make_unique<Impl>(config, obs_dim, act_dim)) {}

DynamicTd3Agent::~DynamicTd3Agent() = default;

UpdateStats DynamicTd3Agent::Update(const Batch& batch) { return impl_->Update(batch); }

void DynamicTd3Agent::OnEpisode(const EpisodeReport& episode) { impl_->lagrange.AddEpisode(episode.cost); }

void DynamicTd3Agent::Act(const float* obs, int batch, float* actions) const { impl_->core.Act(obs, batch, actions); }

void DynamicTd3Agent::QValues(const float* obs, const float* act, int n, float* task1, float* task2, float* cost1,
                              float* cost2) const {
  if (n <= 0) return impl_->core.CriticValues(obs, act, n, nullptr, nullptr);  // rejects n < 0
  std::vector<float> q1(2 * static_cast<size_t>(n)), q2(2 * static_cast<size_t>(n));
  impl_->core.CriticValues(obs, act, n, q1.data(), q2.data());
  for (int i = 0; i < n; ++i) {
    task1[i] = q1[2 * i + kTask];
    cost1[i] = q1[2 * i + kCost];
    task2[i] = q2[2 * i + kTask];
    cost2[i] = q2[2 * i + kCost];
  }
}

DynamicTd3Agent::Targets DynamicTd3Agent::ComputeTargets(const Batch& batch) {
  impl_->core.CheckBatch(batch, /*needs_cost=*/true);
  impl_->core.PrepareBatch(batch, /*update_statistics=*/false);
  const torch::Tensor y = impl_->Targets(batch).contiguous();
  Targets out;
  for (int i = 0; i < batch.size; ++i) {
    out.task.push_back(y[i][kTask].item<float>());
    out.cost.push_back(y[i][kCost].item<float>());
  }
  return out;
}

void DynamicTd3Agent::SetNetworkParameters(const std::string& network, const std::vector<float>& flat) {
  impl_->core.SetNetworkParameters(network, flat);
}

const LagrangeMultiplier& DynamicTd3Agent::lagrange() const { return impl_->lagrange; }
void DynamicTd3Agent::ActorParameters(std::vector<float>* out) const { impl_->core.ActorParameters(out); }
uint64_t DynamicTd3Agent::PolicyLayoutHash() const { return impl_->core.PolicyLayoutHash(); }

util::Status DynamicTd3Agent::Save(const std::string& dir) const {
  return impl_->core.Save(dir, [this](torch::serialize::OutputArchive& a) { impl_->SaveLagrange(a); });
}

util::Status DynamicTd3Agent::Load(const std::string& dir) {
  return impl_->core.Load(dir, [this](torch::serialize::InputArchive& a) { return impl_->LoadLagrange(a); });
}

int64_t DynamicTd3Agent::updates() const { return impl_->core.updates; }
int DynamicTd3Agent::obs_dim() const { return impl_->core.obs_dim; }
int DynamicTd3Agent::act_dim() const { return impl_->core.act_dim; }

}  // namespace dtd3::learner
