// The SAC update, its diagnostics and its checkpoint. Shares the building
// blocks of the TD3 family (ParameterAdam, FrozenParameters, WrapVector from
// td3_core.h; nn::Network; the checkpoint directory of checkpoint.h) but not
// Td3Core itself: SAC has no target actor, a Gaussian actor head and a
// learned temperature.
#include "learner/sac_agent.h"

#include <ATen/CPUGeneratorImpl.h>
#include <google/protobuf/text_format.h>
#include <torch/torch.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "common/nn/network.h"
#include "common/nn/obs_normalizer.h"
#include "common/policy/policy_head.h"
#include "common/util/check.h"
#include "idl/config.pb.h"
#include "learner/checkpoint.h"
#include "learner/td3_core.h"

namespace dtd3::learner {
namespace {

using internal::FrozenParameters;
using internal::ParameterAdam;
using internal::WrapVector;
using nn::Network;
using nn::WrapRows;

constexpr char kKind[] = "SAC";

const config::AgentConfig& Checked(const config::AgentConfig& c, int obs_dim, int act_dim) {
  DTD3_CHECK(obs_dim >= 1 && act_dim >= 1)
      << "SAC: obs_dim (" + std::to_string(obs_dim) + ") and act_dim (" + std::to_string(act_dim) + ") must be >= 1";
  DTD3_CHECK(c.hidden() >= 1) << "agent.hidden (" + std::to_string(c.hidden()) + ") must be >= 1";
  internal::CheckNetwork(c, obs_dim, "SAC");
  return c;
}

void Append(const Network& net, std::vector<torch::Tensor>* out) {
  for (const auto& p : net->parameters()) out->push_back(p);
}

// A reparameterised draw from the tanh-Gaussian with head output y [B, 2A]
// and standard normals eps [B, A]: the action tanh(u), u = mean + std eps,
// and log pi [B]. Differentiable w.r.t. y.
struct Draw {
  torch::Tensor action, log_prob;
};

Draw TanhGaussian(const torch::Tensor& y, const torch::Tensor& eps) {
  static const double kHalfLog2Pi = 0.5 * std::log(2.0 * 3.14159265358979323846);
  const torch::Tensor log_std = nn::GaussianLogStd(y);
  const torch::Tensor u = nn::GaussianMean(y) + log_std.exp().mul(eps);  // same op order as PolicyNetwork::Sample
  // log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2 u)), stable for large |u|.
  const torch::Tensor log_jacobian = (std::log(2.0) - u - torch::softplus(-2.0 * u)).mul(2.0);
  const torch::Tensor log_prob =
      (eps.square().mul(-0.5) - log_std - log_jacobian).sum(1).sub(kHalfLog2Pi * static_cast<double>(eps.size(1)));
  return {torch::tanh(u), log_prob};
}

}  // namespace

struct SacAgent::Impl {
  Impl(const config::AgentConfig& cfg, int obs, int act)
      : config(Checked(cfg, obs, act)),
        obs_dim(obs),
        act_dim(act),
        generator(at::make_generator<at::CPUGeneratorImpl>(cfg.seed())),
        actor(policy::NetworkKindFor(cfg), obs, 0, cfg.hidden(), 2 * act),
        critic1(policy::NetworkKindFor(cfg), obs, act, cfg.hidden(), 1),
        critic2(policy::NetworkKindFor(cfg), obs, act, cfg.hidden(), 1),
        critic1_target(policy::NetworkKindFor(cfg), obs, act, cfg.hidden(), 1),
        critic2_target(policy::NetworkKindFor(cfg), obs, act, cfg.hidden(), 1),
        log_alpha(torch::full({1}, std::log(kSacInitialAlpha), torch::kFloat32).requires_grad_(true)),
        normalizer(obs),
        gamma_n(std::pow(cfg.gamma(), cfg.n_step())),
        target_entropy(-static_cast<double>(act)) {
    nn::ResetParameters(actor, generator);
    nn::ResetParameters(critic1, generator);
    nn::ResetParameters(critic2, generator);
    nn::CopyParameters(critic1, critic1_target);
    nn::CopyParameters(critic2, critic2_target);
    Append(critic1, &critic_params);
    Append(critic2, &critic_params);
    Append(critic1_target, &target_params);
    Append(critic2_target, &target_params);
    for (auto& p : target_params) p.requires_grad_(false);
    actor_optimizer = std::make_unique<ParameterAdam>(actor->parameters(), cfg.actor_lr());
    critic_optimizer = std::make_unique<ParameterAdam>(critic_params, cfg.critic_lr());
    alpha_optimizer = std::make_unique<ParameterAdam>(std::vector<torch::Tensor>{log_alpha}, kSacAlphaLr);
  }

  double Alpha() const { return std::exp(static_cast<double>(log_alpha.item<float>())); }

  void CheckBatch(const Batch& b) const {
    auto fail = [](const std::string& what) { DTD3_CHECK(false) << "SAC batch: " << what; };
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

  // Sizes the scratch for b.size, folds b.obs into the statistics (if
  // asked and agent.obs_norm), normalises s and s' and wraps the raw ones.
  void PrepareBatch(const Batch& b, bool update_statistics) {
    const int64_t n = b.size;
    if (!obs_n.defined() || obs_n.size(0) != n) {
      obs_n = torch::empty({n, obs_dim});
      next_obs_n = torch::empty({n, obs_dim});
      sa = torch::empty({n, obs_dim + act_dim});
      next_sa = torch::empty({n, obs_dim + act_dim});
      next_eps = torch::empty({n, act_dim});
      eps = torch::empty({n, act_dim});
      scaled_reward = torch::empty({n});
    }
    if (update_statistics && config.obs_norm()) normalizer.Update(b.obs, b.size);
    normalizer.Apply(b.obs, b.size, obs_n.data_ptr<float>());
    normalizer.Apply(b.next_obs, b.size, next_obs_n.data_ptr<float>());
    obs_raw = WrapRows(b.obs, b.size, obs_dim);
    next_obs_raw = WrapRows(b.next_obs, b.size, obs_dim);
  }

  // y = k r + g^n (1 - terminated) (min_i Q'_i(s', a') - alpha log pi(a'|s')), a' ~ pi(.|s').
  torch::Tensor Targets(const Batch& b, double alpha) {
    torch::NoGradGuard no_grad;
    next_eps.normal_(0.0, 1.0, generator);
    const Draw next = TanhGaussian(actor.forward(next_obs_n, next_obs_raw), next_eps);
    torch::cat_out(next_sa, {next_obs_n, next.action}, 1);
    torch::Tensor soft_q = torch::min(critic1_target.forward(next_sa, next_obs_raw),
                                      critic2_target.forward(next_sa, next_obs_raw))
                               .view(-1)
                               .sub_(next.log_prob, alpha);
    torch::Tensor reward = WrapVector(b.reward, b.size);
    if (config.reward_scale() != 1.0) {
      reward = torch::mul_out(scaled_reward, reward, static_cast<float>(config.reward_scale()));
    }
    return soft_q.mul_(1.0 - WrapVector(b.terminated, b.size)).mul_(gamma_n).add_(reward);
  }

  UpdateStats Update(const Batch& b) {
    CheckBatch(b);
    const int64_t n = b.size;
    PrepareBatch(b, /*update_statistics=*/true);
    const double alpha = Alpha();
    const torch::Tensor y = Targets(b, alpha);

    UpdateStats stats;
    {
      torch::cat_out(sa, {obs_n, WrapRows(b.act, n, act_dim)}, 1);
      const torch::Tensor q1 = critic1.forward(sa, obs_raw).view(-1);
      const torch::Tensor q2 = critic2.forward(sa, obs_raw).view(-1);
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

    torch::Tensor log_prob;
    {
      FrozenParameters frozen(critic_params);
      eps.normal_(0.0, 1.0, generator);
      const Draw draw = TanhGaussian(actor.forward(obs_n, obs_raw), eps);
      const torch::Tensor sa_pi = torch::cat({obs_n, draw.action}, 1);
      const torch::Tensor q_pi = torch::min(critic1.forward(sa_pi, obs_raw), critic2.forward(sa_pi, obs_raw)).view(-1);
      const torch::Tensor loss = (draw.log_prob * alpha - q_pi).mean();
      actor_optimizer->ZeroGrad();
      loss.backward();
      actor_optimizer->Step();
      stats.actor_loss = loss.item<float>();
      stats.actor_updated = true;
      log_prob = draw.log_prob.detach();
    }
    const torch::Tensor alpha_loss = -(log_alpha * (log_prob + target_entropy)).mean();
    alpha_optimizer->ZeroGrad();
    alpha_loss.backward();
    alpha_optimizer->Step();
    {
      torch::NoGradGuard no_grad;
      at::_foreach_mul_(target_params, 1.0 - config.tau());
      at::_foreach_add_(target_params, critic_params, config.tau());
    }
    stats.metrics.Add("alpha", alpha);
    stats.metrics.Add("entropy", -log_prob.mean().item<double>());
    stats.metrics.Add("alpha_loss", alpha_loss.item<double>());
    ++updates;
    return stats;
  }

  // The actor's output y [n, 2A] on raw observations (normalised here), no autograd.
  torch::Tensor ActorOutput(const float* obs, int n, std::vector<float>* normalised) {
    normalised->resize(static_cast<size_t>(n) * obs_dim);
    normalizer.Apply(obs, n, normalised->data());
    return actor.forward(WrapRows(normalised->data(), n, obs_dim), WrapRows(obs, n, obs_dim));
  }

  void Act(const float* obs, int n, float* actions) {
    DTD3_CHECK(n >= 0) << "SAC Act: batch (" + std::to_string(n) + ") must be >= 0";
    if (n == 0) return;
    std::vector<float> normalised;
    c10::InferenceMode inference;
    torch::Tensor out = torch::from_blob(actions, {n, act_dim}, torch::kFloat32);
    torch::tanh_out(out, nn::GaussianMean(ActorOutput(obs, n, &normalised)));
  }

  void SampleActions(const float* obs, int n, const float* normals, float* actions, float* log_probs) {
    DTD3_CHECK(n >= 0) << "SAC SampleActions: n (" + std::to_string(n) + ") must be >= 0";
    if (n == 0) return;
    std::vector<float> normalised;
    c10::InferenceMode inference;
    const Draw d = TanhGaussian(ActorOutput(obs, n, &normalised), WrapRows(normals, n, act_dim));
    torch::from_blob(actions, {n, act_dim}, torch::kFloat32).copy_(d.action);
    torch::from_blob(log_probs, {n}, torch::kFloat32).copy_(d.log_prob);
  }

  void QValues(const float* obs, const float* act, int n, float* q1, float* q2) {
    DTD3_CHECK(n >= 0) << "SAC QValues: n (" + std::to_string(n) + ") must be >= 0";
    if (n == 0) return;
    std::vector<float> normalised(static_cast<size_t>(n) * obs_dim);
    normalizer.Apply(obs, n, normalised.data());
    c10::InferenceMode inference;
    const torch::Tensor input = torch::cat({WrapRows(normalised.data(), n, obs_dim), WrapRows(act, n, act_dim)}, 1);
    const torch::Tensor raw = WrapRows(obs, n, obs_dim);
    torch::from_blob(q1, {n, 1}, torch::kFloat32).copy_(critic1.forward(input, raw));
    torch::from_blob(q2, {n, 1}, torch::kFloat32).copy_(critic2.forward(input, raw));
  }

  void ActorParameters(std::vector<float>* out) {
    nn::FlattenPolicy(normalizer.mean(), normalizer.inv_std(), actor, out);
  }
  uint64_t LayoutHash() { return nn::PolicyLayoutHash(actor, nn::PolicyHead::kGaussian); }

  void SetNetworkParameters(const std::string& network, const std::vector<float>& flat) {
    std::pair<const char*, Network> networks[] = {{"actor", actor},
                                              {"critic1", critic1},
                                              {"critic2", critic2},
                                              {"critic1_target", critic1_target},
                                              {"critic2_target", critic2_target}};
    for (auto& [key, net] : networks) {
      if (network == key) return nn::LoadFlatParameters(net, flat.data(), flat.size());
    }
    DTD3_CHECK(false) << "SAC SetNetworkParameters: unknown network '" + network + "'";
  }

  util::Status Save(const std::string& dir) {
    util::StatusOr<std::string> began = BeginCheckpoint(dir);
    if (!began.ok()) return began.status();
    const std::string& tmp = *began;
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
      put("critic1_target", *critic1_target);
      put("critic2_target", *critic2_target);
      put("actor_optimizer", *actor_optimizer);
      put("critic_optimizer", *critic_optimizer);
      put("alpha_optimizer", *alpha_optimizer);
      archive.write("log_alpha", log_alpha.detach().clone());
      archive.write("updates", c10::IValue(updates));
      internal::WriteDoubles(archive, "obs_norm_state", normalizer.State());
      archive.write("rng_state", generator.get_state());
      DTD3_RETURN_IF_ERROR(internal::SaveArchiveTo(archive, tmp + "/state.pt"));
    } catch (const c10::Error& e) {
      return util::Status::Internal("checkpoint " + tmp + ": torch archive failed: " + e.what_without_backtrace());
    }
    std::vector<float> flat;
    ActorParameters(&flat);
    std::string config_text;
    google::protobuf::TextFormat::PrintToString(config, &config_text);
    return FinishCheckpoint(tmp, dir, flat, config_text, Manifest());
  }

  CheckpointManifest Manifest() {
    CheckpointManifest manifest;
    manifest.kind = kKind;
    manifest.obs_dim = obs_dim;
    manifest.act_dim = act_dim;
    manifest.hidden = config.hidden();
    manifest.policy_head = nn::PolicyHead::kGaussian;
    manifest.network = actor.kind();
    manifest.policy_layout_hash = LayoutHash();
    manifest.updates = updates;
    return manifest;
  }

  util::Status Load(const std::string& dir) {
    util::StatusOr<std::string> found = ResolveMatchingCheckpoint(dir, Manifest());
    if (!found.ok()) return found.status();
    const std::string& resolved = *found;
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
      get("critic1_target", *critic1_target);
      get("critic2_target", *critic2_target);
      get("actor_optimizer", *actor_optimizer);
      get("critic_optimizer", *critic_optimizer);
      get("alpha_optimizer", *alpha_optimizer);
      torch::Tensor saved_log_alpha, rng_state;
      archive.read("log_alpha", saved_log_alpha);
      TORCH_CHECK(saved_log_alpha.numel() == 1, "log_alpha has ", saved_log_alpha.numel(), " values, expected 1");
      c10::IValue saved_updates;
      archive.read("updates", saved_updates);
      archive.read("rng_state", rng_state);
      if (util::Status st = normalizer.SetState(internal::ReadDoubles(archive, "obs_norm_state")); !st.ok()) {
        return util::Status::DataLoss("checkpoint " + resolved + ": " + st.message());
      }
      {
        torch::NoGradGuard no_grad;
        log_alpha.copy_(saved_log_alpha.reshape({1}));
      }
      generator.set_state(rng_state);
      updates = saved_updates.toInt();
    } catch (const c10::Error& e) {
      return util::Status::DataLoss("checkpoint " + resolved + ": cannot load state.pt: " +
                                    e.what_without_backtrace());
    }
    obs_n = torch::Tensor();  // scratch is rebuilt on the next update
    return util::Status::Ok();
  }

  const config::AgentConfig config;
  const int obs_dim, act_dim;
  at::Generator generator;
  Network actor, critic1, critic2, critic1_target, critic2_target;
  std::vector<torch::Tensor> critic_params, target_params;  // matching order, for Polyak
  torch::Tensor log_alpha;                                  // [1], a leaf
  std::unique_ptr<ParameterAdam> actor_optimizer, critic_optimizer, alpha_optimizer;
  nn::ObsNormalizer normalizer;
  const double gamma_n;  // gamma^n_step
  const double target_entropy;
  int64_t updates = 0;
  // Scratch, [B, ...].
  torch::Tensor obs_n, next_obs_n, sa, next_sa, next_eps, eps, scaled_reward;
  nn::RawState obs_raw, next_obs_raw;  // the batch's raw s, s' (its memory; valid during its update)
};

SacAgent::SacAgent(const config::AgentConfig& config, int obs_dim, int act_dim)
    : impl_(std::make_unique<Impl>(config, obs_dim, act_dim)) {}

SacAgent::~SacAgent() = default;

UpdateStats SacAgent::Update(const Batch& batch) { return impl_->Update(batch); }
void SacAgent::Act(const float* obs, int batch, float* actions) const { impl_->Act(obs, batch, actions); }
void SacAgent::ActorParameters(std::vector<float>* out) const { impl_->ActorParameters(out); }
uint64_t SacAgent::PolicyLayoutHash() const { return impl_->LayoutHash(); }
util::Status SacAgent::Save(const std::string& dir) const { return impl_->Save(dir); }
util::Status SacAgent::Load(const std::string& dir) { return impl_->Load(dir); }
int64_t SacAgent::updates() const { return impl_->updates; }
int SacAgent::obs_dim() const { return impl_->obs_dim; }
int SacAgent::act_dim() const { return impl_->act_dim; }
double SacAgent::alpha() const { return impl_->Alpha(); }
double SacAgent::target_entropy() const { return impl_->target_entropy; }

void SacAgent::QValues(const float* obs, const float* act, int n, float* q1, float* q2) const {
  impl_->QValues(obs, act, n, q1, q2);
}

void SacAgent::SampleActions(const float* obs, int n, const float* normals, float* actions, float* log_probs) const {
  impl_->SampleActions(obs, n, normals, actions, log_probs);
}

std::vector<float> SacAgent::ComputeTargets(const Batch& batch) {
  impl_->CheckBatch(batch);
  impl_->PrepareBatch(batch, /*update_statistics=*/false);
  const torch::Tensor y = impl_->Targets(batch, impl_->Alpha());
  return std::vector<float>(y.data_ptr<float>(), y.data_ptr<float>() + batch.size);
}

void SacAgent::SetNetworkParameters(const std::string& network, const std::vector<float>& flat) {
  impl_->SetNetworkParameters(network, flat);
}

}  // namespace dtd3::learner
