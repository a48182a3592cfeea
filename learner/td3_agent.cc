// The only LibTorch translation unit of learner/: the
// TD3 update, its diagnostics and its checkpoint archive.
#include "learner/td3_agent.h"

#include <ATen/CPUGeneratorImpl.h>
#include <google/protobuf/text_format.h>
#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "common/nn/mlp.h"
#include "common/nn/obs_normalizer.h"
#include "idl/config.pb.h"
#include "learner/checkpoint.h"
#include "learner/fused_adam.h"

namespace dtd3::learner {
namespace {

using nn::Mlp;
using nn::WrapRows;

torch::Tensor WrapVector(const float* data, int64_t n) {
  return torch::from_blob(const_cast<float*>(data), {n}, torch::kFloat32);
}

void AppendParameters(const Mlp& mlp, std::vector<torch::Tensor>* out) {
  for (const auto& p : mlp->parameters()) out->push_back(p);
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
  ParameterAdam(std::vector<torch::Tensor> params, double lr) : params_(std::move(params)), adam_(lr, Sizes(params_)) {}

  void ZeroGrad() {
    for (auto& p : params_) p.mutable_grad() = torch::Tensor();
  }

  void Step() {
    std::vector<float*> data;
    std::vector<const float*> grads;
    std::vector<torch::Tensor> keep_alive;
    data.reserve(params_.size());
    grads.reserve(params_.size());
    keep_alive.reserve(params_.size());
    for (auto& p : params_) {
      TORCH_CHECK(p.grad().defined(), "ParameterAdam: a parameter has no gradient");
      TORCH_CHECK(p.is_contiguous(), "ParameterAdam: parameter is not contiguous");
      keep_alive.push_back(p.grad().contiguous());
      data.push_back(p.data_ptr<float>());
      grads.push_back(keep_alive.back().data_ptr<float>());
    }
    adam_.Step(data, grads);
    // The writes above bypass ATen; bump versions so autograd would notice
    // a stale saved tensor, as it does after torch's in-place optimizers.
    for (auto& p : params_) p.unsafeGetTensorImpl()->bump_version();
  }

  void save(torch::serialize::OutputArchive& archive) const {
    archive.write("steps", c10::IValue(adam_.steps()));
    archive.write("exp_avg", ToTensor(adam_.exp_avg()));
    archive.write("exp_avg_sq", ToTensor(adam_.exp_avg_sq()));
  }

  void load(torch::serialize::InputArchive& archive) {
    c10::IValue steps;
    archive.read("steps", steps);
    FromTensor(archive, "exp_avg", &adam_.exp_avg());
    FromTensor(archive, "exp_avg_sq", &adam_.exp_avg_sq());
    adam_.set_steps(steps.toInt());
  }

 private:
  static std::vector<size_t> Sizes(const std::vector<torch::Tensor>& params) {
    std::vector<size_t> sizes;
    for (const auto& p : params) sizes.push_back(static_cast<size_t>(p.numel()));
    return sizes;
  }
  static torch::Tensor ToTensor(const std::vector<float>& v) {
    return WrapVector(v.data(), static_cast<int64_t>(v.size())).clone();
  }
  static void FromTensor(torch::serialize::InputArchive& archive, const char* key, std::vector<float>* v) {
    torch::Tensor t;
    archive.read(key, t);
    TORCH_CHECK(t.numel() == static_cast<int64_t>(v->size()) && t.scalar_type() == torch::kFloat32, "optimizer ", key,
                " has ", t.numel(), " values, expected ", v->size());
    t = t.contiguous();
    std::memcpy(v->data(), t.data_ptr<float>(), v->size() * sizeof(float));
  }

  std::vector<torch::Tensor> params_;
  FusedAdam adam_;
};

[[noreturn]] void Mismatch(const std::string& dir, const std::string& field, const std::string& saved,
                           const std::string& agent) {
  throw std::runtime_error("checkpoint " + dir + ": " + field + " (" + saved + ") does not match the agent (" + agent +
                           ")");
}

}  // namespace

struct Td3Agent::Impl {
  Impl(const config::AgentConfig& cfg, int obs, int act)
      : config(cfg),
        obs_dim(obs),
        act_dim(act),
        generator(at::make_generator<at::CPUGeneratorImpl>(cfg.seed())),
        actor(obs, cfg.hidden(), act),
        critic1(obs + act, cfg.hidden(), 1),
        critic2(obs + act, cfg.hidden(), 1),
        actor_target(obs, cfg.hidden(), act),
        critic1_target(obs + act, cfg.hidden(), 1),
        critic2_target(obs + act, cfg.hidden(), 1),
        normalizer(obs),
        gamma_n(std::pow(cfg.gamma(), cfg.n_step())) {
    Mlp online[] = {actor, critic1, critic2};
    Mlp targets[] = {actor_target, critic1_target, critic2_target};
    for (int i = 0; i < 3; ++i) {
      nn::ResetParameters(*online[i], generator);
      nn::CopyParameters(*online[i], *targets[i]);
      AppendParameters(online[i], &online_params);
      AppendParameters(targets[i], &target_params);
    }
    for (auto& p : target_params) p.requires_grad_(false);
    AppendParameters(critic1, &critic1_params);
    std::vector<torch::Tensor> critic_params = critic1_params;
    AppendParameters(critic2, &critic_params);
    actor_optimizer = std::make_unique<ParameterAdam>(actor->parameters(), cfg.actor_lr());
    critic_optimizer = std::make_unique<ParameterAdam>(critic_params, cfg.critic_lr());
  }

  void CheckBatch(const Batch& b) const {
    auto fail = [](const std::string& what) { throw std::invalid_argument("TD3 batch: " + what); };
    if (b.size < 1) fail("size (" + std::to_string(b.size) + ") must be >= 1");
    if (b.obs_dim != obs_dim) {
      fail("obs_dim (" + std::to_string(b.obs_dim) + ") must equal the agent's (" + std::to_string(obs_dim) + ")");
    }
    if (b.act_dim != act_dim) {
      fail("act_dim (" + std::to_string(b.act_dim) + ") must equal the agent's (" + std::to_string(act_dim) + ")");
    }
    if (!b.obs || !b.act || !b.reward || !b.next_obs || !b.terminated) {
      fail("obs, act, reward, next_obs and terminated must be non-null");
    }
  }

  // Scratch tensors are reused across updates; they are reallocated only
  // when the batch size changes.
  void EnsureScratch(int64_t batch) {
    if (noise.defined() && noise.size(0) == batch) return;
    noise = torch::empty({batch, act_dim});
    sa = torch::empty({batch, obs_dim + act_dim});
    next_sa = torch::empty({batch, obs_dim + act_dim});
    obs_n = torch::empty({batch, obs_dim});
    next_obs_n = torch::empty({batch, obs_dim});
  }

  // Writes the normalised states of `b` into obs_n / next_obs_n (after
  // folding b.obs into the statistics when that is switched on).
  void NormalizeBatch(const Batch& b, bool update_statistics) {
    if (update_statistics && config.obs_norm()) normalizer.Update(b.obs, b.size);
    normalizer.Apply(b.obs, b.size, obs_n.data_ptr<float>());
    normalizer.Apply(b.next_obs, b.size, next_obs_n.data_ptr<float>());
  }

  // y = r + gamma^n (1 - terminated) min_i Q_i'(s', clip(pi'(s') + eps, -1, 1)),
  // on normalised states; r is the n-step discounted reward the actor sent.
  torch::Tensor Targets(const torch::Tensor& next_obs, const torch::Tensor& reward, const torch::Tensor& terminated) {
    torch::NoGradGuard no_grad;
    const double clip = config.target_noise_clip();
    noise.normal_(0.0, config.target_noise(), generator).clamp_(-clip, clip);
    torch::Tensor next_act = torch::tanh(actor_target->forward(next_obs)).add_(noise).clamp_(-1.0, 1.0);
    torch::cat_out(next_sa, {next_obs, next_act}, 1);
    torch::Tensor next_q = torch::min(critic1_target->forward(next_sa), critic2_target->forward(next_sa)).view(-1);
    return next_q.mul_(1.0 - terminated).mul_(gamma_n).add_(reward);
  }

  UpdateStats Update(const Batch& b) {
    CheckBatch(b);
    const int64_t n = b.size;
    EnsureScratch(n);
    NormalizeBatch(b, /*update_statistics=*/true);
    const torch::Tensor& obs = obs_n;
    const torch::Tensor act = WrapRows(b.act, n, act_dim);
    const torch::Tensor y = Targets(next_obs_n, WrapVector(b.reward, n), WrapVector(b.terminated, n));

    UpdateStats stats;
    {
      torch::cat_out(sa, {obs, act}, 1);
      const torch::Tensor q1 = critic1->forward(sa).view(-1);
      const torch::Tensor q2 = critic2->forward(sa).view(-1);
      const torch::Tensor d1 = q1 - y;
      const torch::Tensor d2 = q2 - y;
      torch::Tensor loss;
      if (b.is_weights) {
        const torch::Tensor w = WrapVector(b.is_weights, n);
        loss = (w * d1.square()).mean() + (w * d2.square()).mean();
      } else {
        loss = d1.square().mean() + d2.square().mean();
      }
      critic_optimizer->ZeroGrad();
      loss.backward();
      critic_optimizer->Step();

      torch::NoGradGuard no_grad;
      stats.critic_loss = loss.item<float>();
      stats.mean_q = q1.mean().item<float>();
      stats.td_errors.resize(static_cast<size_t>(n));
      torch::Tensor td = WrapVector(stats.td_errors.data(), n);
      torch::add_out(td, d1.abs(), d2.abs()).mul_(0.5);
    }

    if (updates % config.policy_delay() == 0) {
      {
        FrozenParameters frozen(critic1_params);
        const torch::Tensor pi = torch::tanh(actor->forward(obs));
        const torch::Tensor actor_loss = -critic1->forward(torch::cat({obs, pi}, 1)).mean();
        actor_optimizer->ZeroGrad();
        actor_loss.backward();
        actor_optimizer->Step();
        stats.actor_loss = actor_loss.item<float>();
      }
      stats.actor_updated = true;
      torch::NoGradGuard no_grad;
      const double tau = config.tau();
      at::_foreach_mul_(target_params, 1.0 - tau);
      at::_foreach_add_(target_params, online_params, tau);
    }
    ++updates;
    return stats;
  }

  void Save(const std::string& dir) const {
    const std::string tmp = BeginCheckpoint(dir);
    try {
      torch::serialize::OutputArchive archive;
      auto put = [&archive](const char* key, const auto& saveable) {
        torch::serialize::OutputArchive nested;
        saveable.save(nested);
        archive.write(key, nested);
      };
      put("actor", *actor);
      put("critic1", *critic1);
      put("critic2", *critic2);
      put("actor_target", *actor_target);
      put("critic1_target", *critic1_target);
      put("critic2_target", *critic2_target);
      put("actor_optimizer", *actor_optimizer);
      put("critic_optimizer", *critic_optimizer);
      archive.write("updates", c10::IValue(updates));
      const std::vector<double> norm_state = normalizer.State();
      archive.write("obs_norm_state", torch::from_blob(const_cast<double*>(norm_state.data()),
                                                       {static_cast<int64_t>(norm_state.size())}, torch::kFloat64)
                                          .clone());
      archive.write("rng_state", generator.get_state());
      archive.save_to(tmp + "/state.pt");
    } catch (const c10::Error& e) {
      throw std::runtime_error("checkpoint " + tmp + ": torch archive failed: " + e.what_without_backtrace());
    }
    std::vector<float> flat;
    nn::FlattenPolicy(normalizer.mean(), normalizer.inv_std(), *actor, &flat);
    WritePolicyFile(tmp, flat);
    std::string config_text;
    google::protobuf::TextFormat::PrintToString(config, &config_text);
    WriteTextFile(tmp + "/agent_config.textproto", config_text);
    CheckpointManifest manifest;
    manifest.kind = config::AgentConfig::Kind_Name(config.kind());
    manifest.obs_dim = obs_dim;
    manifest.act_dim = act_dim;
    manifest.hidden = config.hidden();
    manifest.policy_layout_hash = nn::PolicyLayoutHash(*actor);
    manifest.policy_floats = flat.size();
    manifest.updates = updates;
    WriteManifest(tmp, manifest);  // last: a manifest means the files are complete
    CommitCheckpoint(dir);
  }

  void Load(const std::string& dir) {
    const std::string resolved = ResolveCheckpointDir(dir);
    const CheckpointManifest m = ReadManifest(resolved);
    const std::string kind = config::AgentConfig::Kind_Name(config.kind());
    if (m.kind != kind) Mismatch(resolved, "kind", m.kind, kind);
    if (m.obs_dim != obs_dim) Mismatch(resolved, "obs_dim", std::to_string(m.obs_dim), std::to_string(obs_dim));
    if (m.act_dim != act_dim) Mismatch(resolved, "act_dim", std::to_string(m.act_dim), std::to_string(act_dim));
    if (m.hidden != config.hidden()) {
      Mismatch(resolved, "hidden", std::to_string(m.hidden), std::to_string(config.hidden()));
    }
    try {
      torch::serialize::InputArchive archive;
      archive.load_from(resolved + "/state.pt");
      auto get = [&archive](const char* key, auto& loadable) {
        torch::serialize::InputArchive nested;
        archive.read(key, nested);
        loadable.load(nested);
      };
      get("actor", *actor);
      get("critic1", *critic1);
      get("critic2", *critic2);
      get("actor_target", *actor_target);
      get("critic1_target", *critic1_target);
      get("critic2_target", *critic2_target);
      get("actor_optimizer", *actor_optimizer);
      get("critic_optimizer", *critic_optimizer);
      c10::IValue saved_updates;
      archive.read("updates", saved_updates);
      torch::Tensor rng_state;
      archive.read("rng_state", rng_state);
      generator.set_state(rng_state);
      updates = saved_updates.toInt();
      torch::Tensor norm_state;
      archive.read("obs_norm_state", norm_state);
      norm_state = norm_state.to(torch::kFloat64).contiguous();
      normalizer.SetState(
          std::vector<double>(norm_state.data_ptr<double>(), norm_state.data_ptr<double>() + norm_state.numel()));
    } catch (const c10::Error& e) {
      throw std::runtime_error("checkpoint " + resolved + ": cannot load state.pt: " + e.what_without_backtrace());
    }
    noise = torch::Tensor();  // scratch is rebuilt on the next update
  }

  config::AgentConfig config;
  int obs_dim, act_dim;
  at::Generator generator;
  Mlp actor, critic1, critic2, actor_target, critic1_target, critic2_target;
  std::vector<torch::Tensor> online_params, target_params;  // matching order, for Polyak
  std::vector<torch::Tensor> critic1_params;
  std::unique_ptr<ParameterAdam> actor_optimizer, critic_optimizer;
  nn::ObsNormalizer normalizer;
  const double gamma_n;  // gamma^n_step: the bootstrap discount of an n-step transition
  int64_t updates = 0;
  torch::Tensor noise, sa, next_sa, obs_n, next_obs_n;  // scratch, [B, ...]
};

Td3Agent::Td3Agent(const config::AgentConfig& config, int obs_dim, int act_dim) {
  if (obs_dim < 1 || act_dim < 1) {
    throw std::invalid_argument("TD3: obs_dim (" + std::to_string(obs_dim) + ") and act_dim (" +
                                std::to_string(act_dim) + ") must be >= 1");
  }
  // The full rule set for AgentConfig lives in common/config/validate.cc;
  // these two would otherwise be undefined behaviour here.
  if (config.hidden() < 1) {
    throw std::invalid_argument("agent.hidden (" + std::to_string(config.hidden()) + ") must be >= 1");
  }
  if (config.policy_delay() < 1) {
    throw std::invalid_argument("agent.policy_delay (" + std::to_string(config.policy_delay()) + ") must be >= 1");
  }
  impl_ = std::make_unique<Impl>(config, obs_dim, act_dim);
}

Td3Agent::~Td3Agent() = default;

UpdateStats Td3Agent::Update(const Batch& batch) { return impl_->Update(batch); }

void Td3Agent::Act(const float* obs, int batch, float* actions) const {
  if (batch < 0) throw std::invalid_argument("TD3 Act: batch (" + std::to_string(batch) + ") must be >= 0");
  if (batch == 0) return;
  std::vector<float> normalised(static_cast<size_t>(batch) * impl_->obs_dim);
  impl_->normalizer.Apply(obs, batch, normalised.data());
  c10::InferenceMode inference;
  torch::Tensor out = torch::from_blob(actions, {batch, impl_->act_dim}, torch::kFloat32);
  torch::tanh_out(out, impl_->actor->forward(WrapRows(normalised.data(), batch, impl_->obs_dim)));
}

void Td3Agent::QValues(const float* obs, const float* act, int n, float* q1, float* q2) const {
  if (n < 0) throw std::invalid_argument("TD3 QValues: n (" + std::to_string(n) + ") must be >= 0");
  if (n == 0) return;
  std::vector<float> normalised(static_cast<size_t>(n) * impl_->obs_dim);
  impl_->normalizer.Apply(obs, n, normalised.data());
  c10::InferenceMode inference;
  const torch::Tensor sa =
      torch::cat({WrapRows(normalised.data(), n, impl_->obs_dim), WrapRows(act, n, impl_->act_dim)}, 1);
  torch::from_blob(q1, {n, 1}, torch::kFloat32).copy_(impl_->critic1->forward(sa));
  torch::from_blob(q2, {n, 1}, torch::kFloat32).copy_(impl_->critic2->forward(sa));
}

std::vector<float> Td3Agent::ComputeTargets(const Batch& batch) {
  impl_->CheckBatch(batch);
  const int64_t n = batch.size;
  impl_->EnsureScratch(n);
  impl_->NormalizeBatch(batch, /*update_statistics=*/false);
  const torch::Tensor y =
      impl_->Targets(impl_->next_obs_n, WrapVector(batch.reward, n), WrapVector(batch.terminated, n));
  return std::vector<float>(y.data_ptr<float>(), y.data_ptr<float>() + n);
}

void Td3Agent::ActorParameters(std::vector<float>* out) const {
  nn::FlattenPolicy(impl_->normalizer.mean(), impl_->normalizer.inv_std(), *impl_->actor, out);
}

uint64_t Td3Agent::PolicyLayoutHash() const { return nn::PolicyLayoutHash(*impl_->actor); }
void Td3Agent::Save(const std::string& dir) const { impl_->Save(dir); }
void Td3Agent::Load(const std::string& dir) { impl_->Load(dir); }
int64_t Td3Agent::updates() const { return impl_->updates; }
int Td3Agent::obs_dim() const { return impl_->obs_dim; }
int Td3Agent::act_dim() const { return impl_->act_dim; }

}  // namespace dtd3::learner
