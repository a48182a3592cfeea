// policy.h without LibTorch (library dtd3_nn_lean, for a lean actor): the
// MLP network run by mlp_forward.h over the flat vector itself, the set
// encoder by SetEncoderForward (set_encoder_forward.h); the counts, hashes
// and names come from policy_layout.h, as in the LibTorch build
// (policy.cc), so the two accept the same weights and compute the same
// actions (policy_layout_test.cc, set_encoder_forward_test.cc: max
// |difference| <= 1e-5).
//
// MLP: Forward and Sample keep their activations in a thread_local
// MlpScratch, so concurrent calls (policy.h's threading contract) share
// nothing but the read-only weights, and a thread's calls allocate nothing
// once its scratch has grown to its largest batch. Set encoder: one
// SetEncoderForward behind a mutex (an actor calls from one thread, so it
// is never contended there).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/nn/mlp_forward.h"
#include "common/nn/policy.h"
#include "common/nn/policy_layout.h"
#include "common/nn/set_encoder_forward.h"
#include "common/util/check.h"
#include "common/util/parameter_layout.h"

namespace dtd3::nn {
namespace {

MlpScratch& ThreadScratch() {
  thread_local MlpScratch scratch;
  return scratch;
}

}  // namespace

struct PolicyNetwork::Impl {
  MlpPolicyDims dims;
  NetworkKind network = NetworkKind::kMlp;
  std::vector<float> flat;  // policy.h's flat vector, read in place by the MLP's Forward
  // The set encoder's forward (null for the MLP), guarded by `mu`.
  std::unique_ptr<SetEncoderForward> encoder;
  std::mutex mu;
};

PolicyNetwork::PolicyNetwork(int obs_dim, int act_dim, int hidden, uint64_t seed, PolicyHead head,
                             NetworkKind network) {
  const std::vector<util::ParameterShape> params = PolicyParameterShapes(obs_dim, act_dim, hidden, head, network);
  impl_ = std::make_unique<Impl>();
  impl_->dims = {obs_dim, act_dim, hidden, head};
  impl_->network = network;
  // The identity normalisation (mean 0, 1/std 1), then PyTorch's default
  // Linear init, U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for weights and biases
  // alike. The distribution is torch's; the draws are not (a private
  // mt19937_64 instead of torch's generator), so a seed gives other initial
  // weights than the LibTorch build's. Actors overwrite them with the
  // learner's before they act.
  std::vector<float>& flat = impl_->flat;
  flat.reserve(2 * static_cast<size_t>(obs_dim) + util::CountParameters(params));
  flat.assign(2 * static_cast<size_t>(obs_dim), 0.0f);
  std::fill(flat.begin() + obs_dim, flat.end(), 1.0f);
  util::SymmetricUniform uniform(seed);
  double bound = 0.0;
  for (const util::ParameterShape& p : params) {
    if (p.dims.size() == 2) bound = 1.0 / std::sqrt(static_cast<double>(p.dims[1]));  // a weight; its bias follows
    for (size_t i = 0; i < p.numel(); ++i) flat.push_back(uniform(bound));
  }
  if (network == NetworkKind::kSetEncoder) {
    impl_->encoder = std::make_unique<SetEncoderForward>(obs_dim, act_dim, hidden, head);
    impl_->encoder->Load(flat);
  }
}
PolicyNetwork::~PolicyNetwork() = default;
PolicyNetwork::PolicyNetwork(PolicyNetwork&&) noexcept = default;
PolicyNetwork& PolicyNetwork::operator=(PolicyNetwork&&) noexcept = default;

void PolicyNetwork::Forward(const float* obs, int batch, float* actions_out) const {
  if (impl_->encoder) {
    std::lock_guard<std::mutex> lock(impl_->mu);
    return impl_->encoder->Forward(obs, batch, actions_out);
  }
  MlpPolicyForward(impl_->dims, impl_->flat.data(), obs, batch, /*standard_normals=*/nullptr, &ThreadScratch(),
                   actions_out);
}

void PolicyNetwork::Sample(const float* obs, int batch, const float* standard_normals, float* actions_out) const {
  DTD3_CHECK(standard_normals != nullptr || batch == 0) << "PolicyNetwork::Sample: standard_normals must be non-null";
  if (impl_->encoder) {
    std::lock_guard<std::mutex> lock(impl_->mu);
    return impl_->encoder->Sample(obs, batch, standard_normals, actions_out);
  }
  MlpPolicyForward(impl_->dims, impl_->flat.data(), obs, batch, standard_normals, &ThreadScratch(), actions_out);
}

std::vector<float> PolicyNetwork::FlatParameters() const { return impl_->flat; }

void PolicyNetwork::LoadFlatParameters(const float* flat, size_t n) {
  DTD3_CHECK(n == num_parameters()) << "flat parameter vector has " + std::to_string(n) + " floats, the policy needs " +
                                           std::to_string(num_parameters());
  std::memcpy(impl_->flat.data(), flat, n * sizeof(float));
  if (impl_->encoder) {
    std::lock_guard<std::mutex> lock(impl_->mu);
    impl_->encoder->Load(flat, n);
  }
}

size_t PolicyNetwork::num_parameters() const { return impl_->flat.size(); }
uint64_t PolicyNetwork::LayoutHash() const {
  const MlpPolicyDims& d = impl_->dims;
  return PolicyLayoutHashFor(d.obs_dim, d.act_dim, d.hidden, d.head, impl_->network);
}
int PolicyNetwork::obs_dim() const { return impl_->dims.obs_dim; }
int PolicyNetwork::act_dim() const { return impl_->dims.act_dim; }
int PolicyNetwork::hidden() const { return impl_->dims.hidden; }
PolicyHead PolicyNetwork::head() const { return impl_->dims.head; }
NetworkKind PolicyNetwork::network() const { return impl_->network; }

void SetTorchThreads(int n) {
  DTD3_CHECK(n >= 1) << "torch thread count (" + std::to_string(n) + ") must be >= 1";
  SetOpenBlasThreads(n);  // no LibTorch here: OpenBLAS (mlp_forward.h, AtremInference) is the only pool
}

}  // namespace dtd3::nn
