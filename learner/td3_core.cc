#include "learner/td3_core.h"

#include <google/protobuf/text_format.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "common/policy/policy_head.h"
#include "common/util/check.h"
#include "learner/checkpoint.h"

namespace dtd3::learner::internal {
namespace {

using nn::Network;
using nn::WrapRows;

void AppendParameters(const Network& net, std::vector<torch::Tensor>* out) {
  for (const auto& p : net->parameters()) out->push_back(p);
}

std::vector<size_t> Sizes(const std::vector<torch::Tensor>& params) {
  std::vector<size_t> sizes;
  for (const auto& p : params) sizes.push_back(static_cast<size_t>(p.numel()));
  return sizes;
}

torch::Tensor ToTensor(const std::vector<float>& v) {
  return WrapVector(v.data(), static_cast<int64_t>(v.size())).clone();
}

void FromTensor(torch::serialize::InputArchive& archive, const char* key, std::vector<float>* v) {
  torch::Tensor t;
  archive.read(key, t);
  TORCH_CHECK(t.numel() == static_cast<int64_t>(v->size()) && t.scalar_type() == torch::kFloat32, "optimizer ", key,
              " has ", t.numel(), " values, expected ", v->size());
  t = t.contiguous();
  std::memcpy(v->data(), t.data_ptr<float>(), v->size() * sizeof(float));
}

}  // namespace

void CheckNetwork(const config::AgentConfig& c, int obs_dim, const char* name) {
  DTD3_CHECK(policy::NetworkKindFor(c) != nn::NetworkKind::kSetEncoder || nn::SetEncoderTakesStateDim(obs_dim))
      << std::string(name) + ": agent.network SET_ENCODER takes the EGOCENTRIC state (72 " +
             "values, 87 with perception.pag_kf), not obs_dim " + std::to_string(obs_dim);
}

namespace {

// The constructor's argument checks, run before any member is built. The
// full rule set for AgentConfig lives in common/config/validate.cc; these
// would otherwise be undefined behaviour here.
const config::AgentConfig& Checked(const config::AgentConfig& c, int obs_dim, int act_dim, const char* name,
                                   int critics) {
  DTD3_CHECK(critics == 1 || critics == 2)
      << std::string(name) + ": critics (" + std::to_string(critics) + ") must be 1 or 2";
  DTD3_CHECK(obs_dim >= 1 && act_dim >= 1) << std::string(name) + ": obs_dim (" + std::to_string(obs_dim) +
                                                  ") and act_dim (" + std::to_string(act_dim) + ") must be >= 1";
  DTD3_CHECK(c.hidden() >= 1) << "agent.hidden (" + std::to_string(c.hidden()) + ") must be >= 1";
  DTD3_CHECK(c.policy_delay() >= 1) << "agent.policy_delay (" + std::to_string(c.policy_delay()) + ") must be >= 1";
  CheckNetwork(c, obs_dim, name);
  return c;
}

}  // namespace

ParameterAdam::ParameterAdam(std::vector<torch::Tensor> params, double lr)
    : params_(std::move(params)), adam_(lr, Sizes(params_)) {}

void ParameterAdam::ZeroGrad() {
  for (auto& p : params_) p.mutable_grad() = torch::Tensor();
}

void ParameterAdam::Step() {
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

void ParameterAdam::save(torch::serialize::OutputArchive& archive) const {
  archive.write("steps", c10::IValue(adam_.steps()));
  archive.write("exp_avg", ToTensor(adam_.exp_avg()));
  archive.write("exp_avg_sq", ToTensor(adam_.exp_avg_sq()));
}

void ParameterAdam::load(torch::serialize::InputArchive& archive) {
  c10::IValue steps;
  archive.read("steps", steps);
  FromTensor(archive, "exp_avg", &adam_.exp_avg());
  FromTensor(archive, "exp_avg_sq", &adam_.exp_avg_sq());
  adam_.set_steps(steps.toInt());
}

std::string CheckpointKind(const config::AgentConfig& config) {
  if (config.kind() == config::AgentConfig::DYNAMIC_TD3 && !config.safe_decision()) return "TD3";
  return config::AgentConfig::Kind_Name(config.kind());
}

Td3Core::Td3Core(const config::AgentConfig& cfg, int obs, int act, int outputs, const char* agent_name,
                 int num_critics)
    : config(Checked(cfg, obs, act, agent_name, num_critics)),
      obs_dim(obs),
      act_dim(act),
      critic_outputs(outputs),
      critics(num_critics),
      name(agent_name),
      generator(at::make_generator<at::CPUGeneratorImpl>(cfg.seed())),
      actor(policy::NetworkKindFor(cfg), obs, 0, cfg.hidden(), act),
      critic1(policy::NetworkKindFor(cfg), obs, act, cfg.hidden(), outputs),
      critic2(num_critics == 2 ? Network(policy::NetworkKindFor(cfg), obs, act, cfg.hidden(), outputs) : Network(nullptr)),
      actor_target(policy::NetworkKindFor(cfg), obs, 0, cfg.hidden(), act),
      critic1_target(policy::NetworkKindFor(cfg), obs, act, cfg.hidden(), outputs),
      critic2_target(num_critics == 2 ? Network(policy::NetworkKindFor(cfg), obs, act, cfg.hidden(), outputs)
                                      : Network(nullptr)),
      normalizer(obs),
      gamma_n(std::pow(cfg.gamma(), cfg.n_step())) {
  Network online[] = {actor, critic1, critic2};
  Network targets[] = {actor_target, critic1_target, critic2_target};
  for (int i = 0; i < 1 + critics; ++i) {
    nn::ResetParameters(online[i], generator);
    nn::CopyParameters(online[i], targets[i]);
    AppendParameters(online[i], &online_params);
    AppendParameters(targets[i], &target_params);
  }
  for (auto& p : target_params) p.requires_grad_(false);
  AppendParameters(critic1, &critic1_params);
  std::vector<torch::Tensor> critic_params = critic1_params;
  if (critics == 2) AppendParameters(critic2, &critic_params);
  actor_optimizer = std::make_unique<ParameterAdam>(actor->parameters(), cfg.actor_lr());
  critic_optimizer = std::make_unique<ParameterAdam>(critic_params, cfg.critic_lr());
}

void Td3Core::CheckBatch(const Batch& b, bool needs_cost) const {
  auto fail = [this](const std::string& what) { DTD3_CHECK(false) << name << " batch: " << what; };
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
  if (needs_cost && !b.cost) fail("cost must be non-null (the agent has a cost critic)");
}

void Td3Core::PrepareBatch(const Batch& b, bool update_statistics) {
  const int64_t batch = b.size;
  if (!noise.defined() || noise.size(0) != batch) {
    noise = torch::empty({batch, act_dim});
    sa = torch::empty({batch, obs_dim + act_dim});
    next_sa = torch::empty({batch, obs_dim + act_dim});
    obs_n = torch::empty({batch, obs_dim});
    next_obs_n = torch::empty({batch, obs_dim});
    scaled_reward = torch::empty({batch});
    scaled_cost = torch::empty({batch});
  }
  if (update_statistics && config.obs_norm()) normalizer.Update(b.obs, b.size);
  normalizer.Apply(b.obs, b.size, obs_n.data_ptr<float>());
  normalizer.Apply(b.next_obs, b.size, next_obs_n.data_ptr<float>());
  obs_raw = WrapRows(b.obs, b.size, obs_dim);
  next_obs_raw = WrapRows(b.next_obs, b.size, obs_dim);
}

torch::Tensor Td3Core::ScaledReward(const Batch& b) {
  const torch::Tensor raw = WrapVector(b.reward, b.size);
  if (config.reward_scale() == 1.0) return raw;
  return torch::mul_out(scaled_reward, raw, static_cast<float>(config.reward_scale()));
}

const torch::Tensor& Td3Core::TargetInputs(bool smoothed) {
  torch::NoGradGuard no_grad;
  torch::Tensor next_act = torch::tanh(actor_target.forward(next_obs_n, next_obs_raw));
  if (smoothed) {
    const double clip = config.target_noise_clip();
    noise.normal_(0.0, config.target_noise(), generator).clamp_(-clip, clip);
    next_act.add_(noise).clamp_(-1.0, 1.0);
  }
  torch::cat_out(next_sa, {next_obs_n, next_act}, 1);
  return next_sa;
}

torch::Tensor Td3Core::ScaledCost(const Batch& b) {
  const torch::Tensor raw = WrapVector(b.cost, b.size);
  if (config.cost_scale() == 1.0) return raw;
  return torch::mul_out(scaled_cost, raw, static_cast<float>(config.cost_scale()));
}

double Td3Core::TeacherBcWeight() const {
  const double w = config.teacher_bc_weight();
  const int64_t t_end = config.teacher_bc_decay_updates();
  if (w <= 0 || t_end == 0) return w;
  return updates >= t_end ? 0.0 : w * (1.0 - static_cast<double>(updates) / static_cast<double>(t_end));
}

void Td3Core::AddActorMetrics(UpdateStats* stats) const {
  if (config.bc_weight() > 0) {
    stats->metrics.Add("bc_weight", BcWeight());
    stats->metrics.Add("bc_mse", last_bc_mse);
  }
  if (config.teacher_bc_weight() > 0) {
    stats->metrics.Add("teacher_weight", TeacherBcWeight());
    stats->metrics.Add("teacher_labelled", last_teacher_labelled);
    stats->metrics.Add("teacher_kept", last_teacher_kept);
    stats->metrics.Add("teacher_mse", last_teacher_mse);
  }
}

double Td3Core::BcWeight() const {
  const double w = config.bc_weight();
  const int64_t t_end = config.bc_decay_updates();
  if (w <= 0 || t_end == 0) return w;
  return updates >= t_end ? 0.0 : w * (1.0 - static_cast<double>(updates) / static_cast<double>(t_end));
}

const torch::Tensor& Td3Core::OnlineInputs(const Batch& b) {
  torch::cat_out(sa, {obs_n, WrapRows(b.act, b.size, act_dim)}, 1);
  return sa;
}

void Td3Core::UpdateTargets() {
  torch::NoGradGuard no_grad;
  const double tau = config.tau();
  at::_foreach_mul_(target_params, 1.0 - tau);
  at::_foreach_add_(target_params, online_params, tau);
}

void Td3Core::Act(const float* obs, int n, float* actions) {
  DTD3_CHECK(n >= 0) << name + " Act: batch (" + std::to_string(n) + ") must be >= 0";
  if (n == 0) return;
  std::vector<float> normalised(static_cast<size_t>(n) * obs_dim);
  normalizer.Apply(obs, n, normalised.data());
  c10::InferenceMode inference;
  torch::Tensor out = torch::from_blob(actions, {n, act_dim}, torch::kFloat32);
  torch::tanh_out(out, actor.forward(WrapRows(normalised.data(), n, obs_dim), WrapRows(obs, n, obs_dim)));
}

void Td3Core::CriticValues(const float* obs, const float* act, int n, float* q1, float* q2) {
  DTD3_CHECK(n >= 0) << name + " QValues: n (" + std::to_string(n) + ") must be >= 0";
  if (n == 0) return;
  std::vector<float> normalised(static_cast<size_t>(n) * obs_dim);
  normalizer.Apply(obs, n, normalised.data());
  c10::InferenceMode inference;
  const torch::Tensor input = torch::cat({WrapRows(normalised.data(), n, obs_dim), WrapRows(act, n, act_dim)}, 1);
  const torch::Tensor raw = WrapRows(obs, n, obs_dim);
  torch::from_blob(q1, {n, critic_outputs}, torch::kFloat32).copy_(critic1.forward(input, raw));
  torch::from_blob(q2, {n, critic_outputs}, torch::kFloat32).copy_(critics == 2 ? critic2.forward(input, raw)
                                                                                : torch::from_blob(q1, {n, critic_outputs}));
}

void Td3Core::ActorParameters(std::vector<float>* out) {
  nn::FlattenPolicy(normalizer.mean(), normalizer.inv_std(), actor, out);
}

uint64_t Td3Core::PolicyLayoutHash() { return nn::PolicyLayoutHash(actor); }

void Td3Core::SetNetworkParameters(const std::string& network, const std::vector<float>& flat) {
  std::pair<const char*, Network> networks[] = {{"actor", actor},
                                            {"critic1", critic1},
                                            {"critic2", critic2},
                                            {"actor_target", actor_target},
                                            {"critic1_target", critic1_target},
                                            {"critic2_target", critic2_target}};
  for (auto& [key, net] : networks) {
    if (network == key && !net.is_empty()) return nn::LoadFlatParameters(net, flat.data(), flat.size());
  }
  DTD3_CHECK(false) << name + " SetNetworkParameters: unknown network '" + network + "'";
}

util::Status Td3Core::Save(const std::string& dir, const SaveHook& save_extra) {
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
    put("actor_target", *actor_target);
    put("critic1_target", *critic1_target);
    if (critics == 2) {
      put("critic2", *critic2);
      put("critic2_target", *critic2_target);
    }
    put("actor_optimizer", *actor_optimizer);
    put("critic_optimizer", *critic_optimizer);
    archive.write("updates", c10::IValue(updates));
    WriteDoubles(archive, "obs_norm_state", normalizer.State());
    archive.write("rng_state", generator.get_state());
    if (save_extra) save_extra(archive);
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

CheckpointManifest Td3Core::Manifest() {
  CheckpointManifest manifest;
  manifest.kind = CheckpointKind(config);
  manifest.obs_dim = obs_dim;
  manifest.act_dim = act_dim;
  manifest.hidden = config.hidden();
  manifest.network = actor.kind();
  manifest.policy_layout_hash = PolicyLayoutHash();
  manifest.updates = updates;
  return manifest;
}

util::Status Td3Core::Load(const std::string& dir, const LoadHook& load_extra) {
  util::StatusOr<std::string> found = ResolveMatchingCheckpoint(dir, Manifest());
  if (!found.ok()) return found.status();
  const std::string& resolved = *found;
  auto bad = [&resolved](const util::Status& st) {
    return util::Status::DataLoss("checkpoint " + resolved + ": " + st.message());
  };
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
    get("actor_target", *actor_target);
    get("critic1_target", *critic1_target);
    if (critics == 2) {
      get("critic2", *critic2);
      get("critic2_target", *critic2_target);
    }
    get("actor_optimizer", *actor_optimizer);
    get("critic_optimizer", *critic_optimizer);
    c10::IValue saved_updates;
    archive.read("updates", saved_updates);
    torch::Tensor rng_state;
    archive.read("rng_state", rng_state);
    generator.set_state(rng_state);
    updates = saved_updates.toInt();
    if (util::Status st = normalizer.SetState(ReadDoubles(archive, "obs_norm_state")); !st.ok()) return bad(st);
    if (load_extra) {
      if (util::Status st = load_extra(archive); !st.ok()) return bad(st);
    }
  } catch (const c10::Error& e) {
    return util::Status::DataLoss("checkpoint " + resolved + ": cannot load state.pt: " + e.what_without_backtrace());
  }
  noise = torch::Tensor();  // scratch is rebuilt on the next update
  return util::Status::Ok();
}

}  // namespace dtd3::learner::internal
