// The TD3 update and its diagnostics (and TD3-EE's, which only adds the
// entropy bonus to the target); the networks, optimisers, normalisation and
// checkpoint archive are the shared Td3Core.
#include "learner/td3_agent.h"

#include <torch/torch.h>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "idl/config.pb.h"
#include "learner/entropy_bonus.h"
#include "learner/td3_core.h"

namespace dtd3::learner {

using internal::WrapVector;

namespace {

bool IsTd3Ee(const config::AgentConfig& cfg) { return cfg.kind() == config::AgentConfig::TD3_EE; }

}  // namespace

struct Td3Agent::Impl {
  Impl(const config::AgentConfig& cfg, int obs, int act)
      : core(cfg, obs, act, /*critic_outputs=*/1, IsTd3Ee(cfg) ? "TD3-EE" : "TD3") {
    if (IsTd3Ee(cfg)) {
      const auto& ee = cfg.entropy_explorer();
      // The embedding comes from the agent's seed (two seeds explore differently); a
      // checkpoint carries it, so a resumed agent keeps its embedding.
      bonus.emplace(obs, ee.embed_dim(), ee.k(), cfg.seed() * 0x9E3779B97F4A7C15ull + 0xEE);
    }
  }

  // beta_t = beta0 (1 - decay)^t.
  double BonusWeight() const {
    const auto& ee = core.config.entropy_explorer();
    return ee.beta0() * std::pow(1.0 - ee.decay(), static_cast<double>(core.updates));
  }

  // y = r + gamma^n (1 - terminated) min_i Q_i'(s', clip(pi'(s') + eps, -1, 1)),
  // on normalised states; r is the (scaled) n-step reward the actor sent,
  // plus, for TD3-EE, beta_t times the entropy bonus of the normalised s'.
  torch::Tensor Targets(const Batch& b, bool update_statistics) {
    const torch::Tensor& next_sa = core.TargetInputs();
    torch::NoGradGuard no_grad;
    torch::Tensor next_q = torch::min(core.critic1_target.forward(next_sa, core.next_obs_raw),
                                      core.critic2_target.forward(next_sa, core.next_obs_raw))
                               .view(-1);
    torch::Tensor y = next_q.mul_(1.0 - WrapVector(b.terminated, b.size)).mul_(core.gamma_n).add_(core.ScaledReward(b));
    if (bonus) {
      if (!bonus_values.defined() || bonus_values.size(0) != b.size) bonus_values = torch::empty({b.size});
      bonus->Compute(core.next_obs_n.data_ptr<float>(), b.size, update_statistics, bonus_values.data_ptr<float>());
      beta = BonusWeight();
      y.add_(bonus_values, beta);
    }
    return y;
  }

  UpdateStats Update(const Batch& b) {
    core.CheckBatch(b, /*needs_cost=*/false);
    const int64_t n = b.size;
    core.PrepareBatch(b, /*update_statistics=*/true);
    const torch::Tensor y = Targets(b, /*update_statistics=*/true);

    UpdateStats stats;
    {
      const torch::Tensor& sa = core.OnlineInputs(b);
      const torch::Tensor q1 = core.critic1.forward(sa, core.obs_raw).view(-1);
      const torch::Tensor q2 = core.critic2.forward(sa, core.obs_raw).view(-1);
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
      stats.actor_loss = core.StepActor([](const torch::Tensor& q1) { return q1.select(1, 0); }, b);
      stats.actor_updated = true;
      core.UpdateTargets();
      core.AddActorMetrics(&stats);
    }
    if (bonus) {
      stats.metrics.Add("ee_beta", beta);
      stats.metrics.Add("ee_bonus", beta * bonus_values.mean().item<double>());
      stats.metrics.Add("ee_log_knn_distance", bonus->last_mean_log_distance());
    }
    ++core.updates;
    return stats;
  }

  void SaveExtra(torch::serialize::OutputArchive& archive) const {
    if (!bonus) return;
    internal::WriteDoubles(archive, "entropy_bonus_state", bonus->State());
  }
  util::Status LoadExtra(torch::serialize::InputArchive& archive) {
    if (!bonus) return util::Status::Ok();
    return bonus->SetState(internal::ReadDoubles(archive, "entropy_bonus_state"));
  }

  internal::Td3Core core;
  std::optional<EntropyBonus> bonus;  // TD3-EE only
  torch::Tensor bonus_values;         // [B] scratch
  double beta = 0;                    // beta_t of the last target computation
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
  const torch::Tensor y = impl_->Targets(batch, /*update_statistics=*/false);
  return std::vector<float>(y.data_ptr<float>(), y.data_ptr<float>() + batch.size);
}

void Td3Agent::ActorParameters(std::vector<float>* out) const { impl_->core.ActorParameters(out); }
uint64_t Td3Agent::PolicyLayoutHash() const { return impl_->core.PolicyLayoutHash(); }
util::Status Td3Agent::Save(const std::string& dir) const {
  return impl_->core.Save(dir, [this](torch::serialize::OutputArchive& a) { impl_->SaveExtra(a); });
}
util::Status Td3Agent::Load(const std::string& dir) {
  return impl_->core.Load(dir, [this](torch::serialize::InputArchive& a) { return impl_->LoadExtra(a); });
}
int64_t Td3Agent::updates() const { return impl_->core.updates; }
int Td3Agent::obs_dim() const { return impl_->core.obs_dim; }
int Td3Agent::act_dim() const { return impl_->core.act_dim; }

}  // namespace dtd3::learner
