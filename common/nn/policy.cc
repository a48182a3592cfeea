// Implements both policy.h and the private mlp.h: one LibTorch translation
// unit for common/nn keeps the build cheap (each one costs ~a minute).
#include "common/nn/policy.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>

#include "common/nn/mlp.h"
#include "common/nn/mlp_forward.h"
#include "common/nn/network.h"
#include "common/nn/obs_normalizer.h"
#include "common/nn/policy_layout.h"
#include "common/util/check.h"

namespace dtd3::nn {

// ---------------------------------------------------------------- mlp.h

MlpImpl::MlpImpl(int in_dim, int hidden, int out_dim) : in_dim_(in_dim), hidden_(hidden), out_dim_(out_dim) {
  CheckMlpDimensions(in_dim, hidden, out_dim);
  fc1_ = register_module("fc1", torch::nn::Linear(in_dim, hidden));
  fc2_ = register_module("fc2", torch::nn::Linear(hidden, hidden));
  fc3_ = register_module("fc3", torch::nn::Linear(hidden, out_dim));
}

torch::Tensor MlpImpl::forward(const torch::Tensor& x) {
  torch::Tensor h = fc1_->forward(x).relu_();
  h = fc2_->forward(h).relu_();
  return fc3_->forward(h);
}

void ResetParameters(MlpImpl& mlp, at::Generator& generator) {
  torch::NoGradGuard no_grad;
  for (auto& module : mlp.children()) {
    auto* linear = module->as<torch::nn::LinearImpl>();
    const double bound = 1.0 / std::sqrt(static_cast<double>(linear->weight.size(1)));
    linear->weight.uniform_(-bound, bound, generator);
    linear->bias.uniform_(-bound, bound, generator);
  }
}

void CopyParameters(MlpImpl& src, MlpImpl& dst) {
  torch::NoGradGuard no_grad;
  auto from = src.parameters();
  auto to = dst.parameters();
  TORCH_CHECK(from.size() == to.size(), "CopyParameters: architectures differ");
  for (size_t i = 0; i < from.size(); ++i) to[i].copy_(from[i]);
}

size_t CountParameters(const MlpImpl& mlp) {
  size_t n = 0;
  for (const auto& p : mlp.parameters()) n += static_cast<size_t>(p.numel());
  return n;
}

void FlattenParameters(const MlpImpl& mlp, float* out) {
  for (const auto& p : mlp.parameters()) {
    const torch::Tensor c = p.detach().contiguous();
    std::memcpy(out, c.data_ptr<float>(), sizeof(float) * static_cast<size_t>(c.numel()));
    out += c.numel();
  }
}

void LoadFlatParameters(MlpImpl& mlp, const float* flat, size_t n) {
  const size_t expected = CountParameters(mlp);
  DTD3_CHECK(n == expected) << "flat parameter vector has " + std::to_string(n) + " floats, the network needs " +
                                   std::to_string(expected);
  torch::NoGradGuard no_grad;
  for (auto& p : mlp.parameters()) {
    p.copy_(WrapRows(flat, 1, p.numel()).view(p.sizes()));
    flat += p.numel();
  }
}

size_t PolicyParameterCount(const MlpImpl& actor) {
  return 2 * static_cast<size_t>(actor.in_dim()) + CountParameters(actor);
}

void FlattenPolicy(const std::vector<float>& obs_mean, const std::vector<float>& obs_inv_std, const MlpImpl& actor,
                   std::vector<float>* out) {
  const size_t d = static_cast<size_t>(actor.in_dim());
  TORCH_CHECK(obs_mean.size() == d && obs_inv_std.size() == d, "FlattenPolicy: statistics do not match obs_dim");
  out->resize(PolicyParameterCount(actor));
  std::copy(obs_mean.begin(), obs_mean.end(), out->begin());
  std::copy(obs_inv_std.begin(), obs_inv_std.end(), out->begin() + d);
  FlattenParameters(actor, out->data() + 2 * d);
}

uint64_t PolicyLayoutHash(const MlpImpl& actor, PolicyHead head) {
  const bool gaussian = head == PolicyHead::kGaussian;
  TORCH_CHECK(!gaussian || actor.out_dim() % 2 == 0, "PolicyLayoutHash: a Gaussian head needs an even out_dim, not ",
              actor.out_dim());
  return PolicyLayoutHashOf(NetworkKind::kMlp, head, actor.in_dim(), gaussian ? actor.out_dim() / 2 : actor.out_dim(),
                            actor.hidden(), MlpParameterShapes(actor.in_dim(), actor.hidden(), actor.out_dim()));
}

// ------------------------------------------------------------- policy.h
// (policy.h's free functions other than SetTorchThreads are in policy_layout.cc.)

struct PolicyNetwork::Impl {
  Impl(int obs_dim, int act_dim_, int hidden, uint64_t seed, PolicyHead head_, NetworkKind network)
      : net(network, obs_dim, /*act_in=*/0, hidden, PolicyHeadOutputs(act_dim_, head_)),
        act_dim(act_dim_),
        head(head_),
        obs_mean(torch::zeros({1, obs_dim})),
        obs_inv_std(torch::ones({1, obs_dim})) {
    at::Generator generator = at::make_generator<at::CPUGeneratorImpl>(seed);
    ResetParameters(net, generator);
    net->eval();
  }
  // The network's raw output y [batch, out] on normalised observations
  // (and, for the set encoder's entity features, the raw ones).
  torch::Tensor Output(const float* obs, int batch) {
    const torch::Tensor raw = WrapRows(obs, batch, net.state_dim());
    const torch::Tensor x = (raw - obs_mean).mul_(obs_inv_std).clamp_(-kObsNormClip, kObsNormClip);
    return net.forward(x, raw);
  }
  Network net;
  int act_dim;
  PolicyHead head;
  torch::Tensor obs_mean, obs_inv_std;  // [1, obs_dim]
};

PolicyNetwork::PolicyNetwork(int obs_dim, int act_dim, int hidden, uint64_t seed, PolicyHead head,
                             NetworkKind network)
    : impl_(std::make_unique<Impl>(obs_dim, act_dim, hidden, seed, head, network)) {}
PolicyNetwork::~PolicyNetwork() = default;
PolicyNetwork::PolicyNetwork(PolicyNetwork&&) noexcept = default;
PolicyNetwork& PolicyNetwork::operator=(PolicyNetwork&&) noexcept = default;

void PolicyNetwork::Forward(const float* obs, int batch, float* actions_out) const {
  DTD3_CHECK(batch >= 0) << "PolicyNetwork::Forward batch (" + std::to_string(batch) + ") must be >= 0";
  if (batch == 0) return;
  c10::InferenceMode inference;
  torch::Tensor out = torch::from_blob(actions_out, {batch, impl_->act_dim}, torch::kFloat32);
  const torch::Tensor y = impl_->Output(obs, batch);
  torch::tanh_out(out, impl_->head == PolicyHead::kGaussian ? GaussianMean(y) : y);
}

void PolicyNetwork::Sample(const float* obs, int batch, const float* standard_normals, float* actions_out) const {
  DTD3_CHECK(impl_->head == PolicyHead::kGaussian)
      << "PolicyNetwork::Sample needs the Gaussian head; this policy is deterministic";
  DTD3_CHECK(batch >= 0) << "PolicyNetwork::Sample batch (" + std::to_string(batch) + ") must be >= 0";
  if (batch == 0) return;
  c10::InferenceMode inference;
  torch::Tensor out = torch::from_blob(actions_out, {batch, impl_->act_dim}, torch::kFloat32);
  const torch::Tensor y = impl_->Output(obs, batch);
  const torch::Tensor eps = WrapRows(standard_normals, batch, impl_->act_dim);
  // mean + std * eps, as the learner computes it (so eps = 0 gives tanh(mean) bit for bit).
  torch::tanh_out(out, GaussianMean(y) + GaussianLogStd(y).exp_().mul_(eps));
}

std::vector<float> PolicyNetwork::FlatParameters() const {
  const int64_t d = impl_->net.state_dim();
  std::vector<float> flat(num_parameters());
  std::memcpy(flat.data(), impl_->obs_mean.data_ptr<float>(), d * sizeof(float));
  std::memcpy(flat.data() + d, impl_->obs_inv_std.data_ptr<float>(), d * sizeof(float));
  FlattenParameters(impl_->net, flat.data() + 2 * d);
  return flat;
}

void PolicyNetwork::LoadFlatParameters(const float* flat, size_t n) {
  const size_t d = static_cast<size_t>(impl_->net.state_dim());
  DTD3_CHECK(n == num_parameters()) << "flat parameter vector has " + std::to_string(n) + " floats, the policy needs " +
                                           std::to_string(num_parameters());
  nn::LoadFlatParameters(impl_->net, flat + 2 * d, n - 2 * d);
  std::memcpy(impl_->obs_mean.data_ptr<float>(), flat, d * sizeof(float));
  std::memcpy(impl_->obs_inv_std.data_ptr<float>(), flat + d, d * sizeof(float));
}

size_t PolicyNetwork::num_parameters() const { return PolicyParameterCount(impl_->net); }
uint64_t PolicyNetwork::LayoutHash() const { return PolicyLayoutHash(impl_->net, impl_->head); }
int PolicyNetwork::obs_dim() const { return impl_->net.state_dim(); }
int PolicyNetwork::act_dim() const { return impl_->act_dim; }
PolicyHead PolicyNetwork::head() const { return impl_->head; }
NetworkKind PolicyNetwork::network() const { return impl_->net.kind(); }
int PolicyNetwork::hidden() const { return impl_->net.hidden(); }

void SetTorchThreads(int n) {
  DTD3_CHECK(n >= 1) << "torch thread count (" + std::to_string(n) + ") must be >= 1";
  torch::set_num_threads(n);
  static std::once_flag interop_once;
  std::call_once(interop_once, [n] { at::set_num_interop_threads(n); });
  SetOpenBlasThreads(n);  // the BLAS LibTorch runs on, and AtremInference's
}

}  // namespace dtd3::nn
