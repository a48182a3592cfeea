// network.h: the set encoder and the Network handle over either kind.
#include "common/nn/network.h"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "common/env/types.h"
#include "common/util/check.h"

namespace dtd3::nn {
namespace {

static_assert(env::kStaticSlots == 3 && env::kDynamicSlots == 5, "the encoder's index tables assume 3 + 5 slots");
static_assert(kSetEncoderFusedExtraDim == 3 * env::kDynamicSlots, "future positions (2) and confidence per threat");

torch::Tensor Index(const std::vector<int64_t>& columns) {
  return torch::tensor(c10::ArrayRef<int64_t>(columns), torch::kInt64);
}

// [masked max, masked mean] over dim 1 of h [B, N, W] with mask m [B, N, 1].
// h >= 0 (ReLU), so the max over h * m is the max over the present entities,
// and 0 for an empty set.
torch::Tensor Pool(const torch::Tensor& h, const torch::Tensor& m) {
  const torch::Tensor hm = h * m;
  return torch::cat({hm.amax(1), hm.sum(1).div_(m.sum(1).clamp_min_(1.0))}, 1);
}

// ReLU(L2(ReLU(L1(x)))) per entity: x [B, N, F] -> [B, N, W], as 2-D addmm.
torch::Tensor Embed(torch::nn::Linear& l1, torch::nn::Linear& l2, const torch::Tensor& x) {
  const int64_t b = x.size(0), n = x.size(1);
  torch::Tensor h = l1->forward(x.reshape({b * n, x.size(2)})).relu_();
  return l2->forward(h).relu_().view({b, n, -1});
}

size_t CountModule(const torch::nn::Module& m) {
  size_t n = 0;
  for (const auto& p : m.parameters()) n += static_cast<size_t>(p.numel());
  return n;
}

}  // namespace

// ------------------------------------------------------------ SetEncoder

SetEncoderImpl::SetEncoderImpl(int state_dim, int act_in, int hidden, int out_dim)
    : state_dim_(state_dim),
      act_in_(act_in),
      hidden_(hidden),
      out_dim_(out_dim),
      fused_(state_dim == env::kObsDimEgocentric + kSetEncoderFusedExtraDim) {
  CheckSetEncoderDimensions(state_dim, act_in, hidden, out_dim);
  std::vector<int64_t> global;
  for (int c = env::kObsUavPos; c < env::kObsStatic; ++c) global.push_back(c);  // UAV, goal: 0..8
  for (int c : {env::kObsHeading, env::kObsHeading + 1}) global.push_back(c);
  for (int c = env::kObsEgoGoalDir; c < env::kObsEgoStatic; ++c) global.push_back(c);  // ego goal dir, ego vel
  std::vector<int64_t> statics, threats;
  for (int i = 0; i < env::kStaticSlots; ++i) {
    const int ego = env::kObsEgoStatic + env::kEgoStaticStride * i;
    for (int c : {ego, ego + 1, ego + 2, env::kObsStatic + 2 * i, env::kObsStatic + 2 * i + 1,
                  env::kObsStaticRadius + i}) {
      statics.push_back(c);
    }
  }
  const int d = env::kObsDimEgocentric;
  for (int j = 0; j < env::kDynamicSlots; ++j) {
    const int ego = env::kObsEgoDynamic + env::kEgoDynamicStride * j;
    for (int c : {ego, ego + 1, ego + 2, ego + 3, ego + 4, env::kObsDynamic + 2 * j, env::kObsDynamic + 2 * j + 1}) {
      threats.push_back(c);
    }
    if (fused_) {
      for (int c : {d + 2 * j, d + 2 * j + 1, d + 2 * env::kDynamicSlots + j}) threats.push_back(c);
    }
  }
  TORCH_CHECK(static_cast<int>(global.size()) == kSetEncoderGlobalDim, "set encoder: global index table");
  global_index_ = Index(global);
  static_index_ = Index(statics);
  threat_index_ = Index(threats);
  const int threat_in = kSetEncoderThreatFeatures + (fused_ ? kSetEncoderFusedFeatures : 0);
  static_fc1_ = register_module("static_fc1", torch::nn::Linear(kSetEncoderStaticFeatures, kSetEncoderWidth));
  static_fc2_ = register_module("static_fc2", torch::nn::Linear(kSetEncoderWidth, kSetEncoderWidth));
  threat_fc1_ = register_module("threat_fc1", torch::nn::Linear(threat_in, kSetEncoderWidth));
  threat_fc2_ = register_module("threat_fc2", torch::nn::Linear(kSetEncoderWidth, kSetEncoderWidth));
  head_fc1_ = register_module("head_fc1", torch::nn::Linear(kSetEncoderHeadInputs + act_in, hidden));
  head_fc2_ = register_module("head_fc2", torch::nn::Linear(hidden, hidden));
  head_fc3_ = register_module("head_fc3", torch::nn::Linear(hidden, out_dim));
}

void SetEncoderImpl::StaticFeatures(const torch::Tensor& raw, torch::Tensor* features, torch::Tensor* mask) const {
  const int64_t b = raw.size(0);
  const torch::Tensor x = raw.index_select(1, static_index_).view({b, env::kStaticSlots, kSetEncoderStaticFeatures});
  *mask = x.narrow(2, 2, 1).gt(0).to(torch::kFloat32);
  *features = x * *mask;
}

void SetEncoderImpl::ThreatFeatures(const torch::Tensor& raw, torch::Tensor* features, torch::Tensor* mask) const {
  const int64_t b = raw.size(0);
  const torch::Tensor x = raw.index_select(1, threat_index_).view({b, env::kDynamicSlots, -1});
  const torch::Tensor proximity = x.narrow(2, 2, 1);
  *mask = proximity.gt(0).to(torch::kFloat32);
  // Constant-velocity closest approach in the body frame, in metres and seconds.
  const torch::Tensor distance =
      proximity.clamp_min(1e-12).log_().mul_(-env::kEgoProximityScaleM).add_(kSetEncoderRadiiM).clamp_min_(0.0);
  const torch::Tensor p = x.narrow(2, 0, 2) * distance;
  const torch::Tensor v = x.narrow(2, 3, 2) * kSetEncoderVMaxMps;
  const torch::Tensor t = (p * v).sum(2, true).neg_().div_((v * v).sum(2, true).add_(1e-6)).clamp_(0.0, kSetEncoderHorizonS);
  const torch::Tensor miss = (p + v * t).square().sum(2, true).sqrt_();
  *features = torch::cat({x, t.div(kSetEncoderHorizonS), miss.div_(kSetEncoderMissScaleM).clamp_max_(kSetEncoderMissMax)}, 2)
                  .mul_(*mask);
}

const RawState::Entities& SetEncoderImpl::EntitiesOf(const RawState& raw) const {
  const torch::Tensor& rows = raw.rows();
  TORCH_CHECK(rows.defined() && rows.dim() == 2 && rows.size(1) == state_dim_, "set encoder: raw rows must be [B, ",
              state_dim_, "]");
  if (!raw.entities_) {
    // Encoders of one state_dim have the same index tables, so the features
    // are the same whichever encoder computes them.
    auto e = std::make_shared<RawState::Entities>();
    torch::NoGradGuard no_grad;
    StaticFeatures(rows, &e->statics, &e->static_mask);
    ThreatFeatures(rows, &e->threats, &e->threat_mask);
    raw.entities_ = std::move(e);
  }
  return *raw.entities_;
}

torch::Tensor SetEncoderImpl::forward(const torch::Tensor& input, const RawState& raw) {
  const RawState::Entities& e = EntitiesOf(raw);
  TORCH_CHECK(raw.rows().size(0) == input.size(0), "set encoder: raw rows (", raw.rows().size(0), ") and input rows (",
              input.size(0), ") differ");
  std::vector<torch::Tensor> parts = {input.index_select(1, global_index_),
                                      Pool(Embed(static_fc1_, static_fc2_, e.statics), e.static_mask),
                                      Pool(Embed(threat_fc1_, threat_fc2_, e.threats), e.threat_mask)};
  if (act_in_ > 0) parts.push_back(input.narrow(1, state_dim_, act_in_));
  torch::Tensor h = head_fc1_->forward(torch::cat(parts, 1)).relu_();
  h = head_fc2_->forward(h).relu_();
  return head_fc3_->forward(h);
}

// --------------------------------------------------------------- Network

Network::Network(NetworkKind kind, int state_dim, int act_in, int hidden, int out_dim)
    : kind_(kind), state_dim_(state_dim) {
  if (kind == NetworkKind::kMlp) {
    auto m = std::make_shared<MlpImpl>(state_dim + act_in, hidden, out_dim);
    mlp_ = m.get();
    module_ = std::move(m);
  } else if (kind == NetworkKind::kSetEncoder) {
    auto m = std::make_shared<SetEncoderImpl>(state_dim, act_in, hidden, out_dim);
    encoder_ = m.get();
    module_ = std::move(m);
  } else {
    DTD3_CHECK(false) << "network kind (" + std::to_string(static_cast<int>(kind)) + ") is unknown";
  }
}

torch::Tensor Network::forward(const torch::Tensor& input, const RawState& raw) const {
  return mlp_ ? mlp_->forward(input) : encoder_->forward(input, raw);
}

int Network::in_dim() const { return mlp_ ? mlp_->in_dim() : encoder_->in_dim(); }
int Network::hidden() const { return mlp_ ? mlp_->hidden() : encoder_->hidden(); }
int Network::out_dim() const { return mlp_ ? mlp_->out_dim() : encoder_->out_dim(); }

void ResetParameters(Network& net, at::Generator& generator) {
  if (net.mlp()) return ResetParameters(*net.mlp(), generator);
  torch::NoGradGuard no_grad;
  for (auto& module : net->modules(/*include_self=*/false)) {
    auto* linear = module->as<torch::nn::LinearImpl>();
    if (linear == nullptr) continue;
    const double bound = 1.0 / std::sqrt(static_cast<double>(linear->weight.size(1)));
    linear->weight.uniform_(-bound, bound, generator);
    linear->bias.uniform_(-bound, bound, generator);
  }
}

void CopyParameters(const Network& src, const Network& dst) {
  TORCH_CHECK(src.kind() == dst.kind(), "CopyParameters: network kinds differ");
  if (src.mlp()) return CopyParameters(*src.mlp(), *dst.mlp());
  torch::NoGradGuard no_grad;
  auto from = src->parameters();
  auto to = dst->parameters();
  TORCH_CHECK(from.size() == to.size(), "CopyParameters: architectures differ");
  for (size_t i = 0; i < from.size(); ++i) to[i].copy_(from[i]);
}

size_t CountParameters(const Network& net) { return net.mlp() ? CountParameters(*net.mlp()) : CountModule(*net); }

void FlattenParameters(const Network& net, float* out) {
  if (net.mlp()) return FlattenParameters(*net.mlp(), out);
  for (const auto& p : net->parameters()) {
    const torch::Tensor c = p.detach().contiguous();
    std::memcpy(out, c.data_ptr<float>(), sizeof(float) * static_cast<size_t>(c.numel()));
    out += c.numel();
  }
}

void LoadFlatParameters(Network& net, const float* flat, size_t n) {
  if (net.mlp()) return LoadFlatParameters(*net.mlp(), flat, n);
  const size_t expected = CountModule(*net);
  DTD3_CHECK(n == expected) << "flat parameter vector has " + std::to_string(n) + " floats, the network needs " +
                                   std::to_string(expected);
  torch::NoGradGuard no_grad;
  for (auto& p : net->parameters()) {
    p.copy_(WrapRows(flat, 1, p.numel()).view(p.sizes()));
    flat += p.numel();
  }
}

size_t PolicyParameterCount(const Network& actor) {
  return actor.mlp() ? PolicyParameterCount(*actor.mlp())
                     : 2 * static_cast<size_t>(actor.state_dim()) + CountModule(*actor);
}

void FlattenPolicy(const std::vector<float>& obs_mean, const std::vector<float>& obs_inv_std, const Network& actor,
                   std::vector<float>* out) {
  if (actor.mlp()) return FlattenPolicy(obs_mean, obs_inv_std, *actor.mlp(), out);
  const size_t d = static_cast<size_t>(actor.state_dim());
  TORCH_CHECK(obs_mean.size() == d && obs_inv_std.size() == d, "FlattenPolicy: statistics do not match obs_dim");
  out->resize(PolicyParameterCount(actor));
  std::copy(obs_mean.begin(), obs_mean.end(), out->begin());
  std::copy(obs_inv_std.begin(), obs_inv_std.end(), out->begin() + d);
  FlattenParameters(actor, out->data() + 2 * d);
}

uint64_t PolicyLayoutHash(const Network& actor, PolicyHead head) {
  if (actor.mlp()) return PolicyLayoutHash(*actor.mlp(), head);
  const bool gaussian = head == PolicyHead::kGaussian;
  const int out = actor.out_dim();
  TORCH_CHECK(!gaussian || out % 2 == 0, "PolicyLayoutHash: a Gaussian head needs an even out_dim, not ", out);
  const SetEncoderImpl& e = *actor.encoder();
  return PolicyLayoutHashOf(NetworkKind::kSetEncoder, head, e.state_dim(), gaussian ? out / 2 : out, e.hidden(),
                            SetEncoderParameterShapes(e.state_dim(), e.act_in(), e.hidden(), out));
}

}  // namespace dtd3::nn
