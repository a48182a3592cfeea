// Private to common/nn and learner/: the LibTorch MLP shared by the actor's
// PolicyNetwork and the learner's agents. Includes <torch/torch.h>, so it must
// never be included from a header that other components include.
//
// Architecture: Linear(in, h) - ReLU - Linear(h, h) - ReLU - Linear(h, out),
// no output activation (callers add tanh for policies). Parameters, in the
// fixed order used by every flat-vector function below:
//   fc1.weight [h, in], fc1.bias [h], fc2.weight [h, h], fc2.bias [h],
//   fc3.weight [out, h], fc3.bias [out]   (row-major, float32)
#ifndef DTD3_COMMON_NN_MLP_H_
#define DTD3_COMMON_NN_MLP_H_

#include <torch/torch.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/nn/policy.h"

namespace dtd3::nn {

class MlpImpl : public torch::nn::Module {
 public:
  MlpImpl(int in_dim, int hidden, int out_dim);

  // x: [B, in] -> [B, out]. Uses in-place ReLU on fresh outputs (safe under
  // autograd: addmm does not save its result).
  torch::Tensor forward(const torch::Tensor& x);

  int in_dim() const { return in_dim_; }
  int hidden() const { return hidden_; }
  int out_dim() const { return out_dim_; }

 private:
  int in_dim_, hidden_, out_dim_;
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr}, fc3_{nullptr};
};
TORCH_MODULE(Mlp);

// Re-draws every parameter from PyTorch's default nn.Linear distribution,
// U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for weights and biases alike (that is
// what kaiming_uniform_(a=sqrt(5)) reduces to), from `generator` instead of
// the global one, so construction never touches global RNG state.
void ResetParameters(MlpImpl& mlp, at::Generator& generator);

// Copies `src` parameters into `dst` (same architecture), no autograd.
void CopyParameters(MlpImpl& src, MlpImpl& dst);

// Total number of float parameters.
size_t CountParameters(const MlpImpl& mlp);

// Writes all parameters, in the order above, into out[0 .. CountParameters).
void FlattenParameters(const MlpImpl& mlp, float* out);

// Inverse of FlattenParameters. `n` must equal CountParameters (a
// DTD3_CHECK naming both numbers).
void LoadFlatParameters(MlpImpl& mlp, const float* flat, size_t n);

// The policy's flat vector (see policy.h): obs_mean [in], obs_inv_std [in],
// then the actor's parameters as FlattenParameters writes them.
size_t PolicyParameterCount(const MlpImpl& actor);
void FlattenPolicy(const std::vector<float>& obs_mean, const std::vector<float>& obs_inv_std, const MlpImpl& actor,
                   std::vector<float>* out);

// FNV-1a 64 over "policy:obsnorm;obs=<in>;act=<out>;hidden=<h>;" followed by
// "<name>:<d0>x<d1>;" for every parameter, so weights from a differently
// shaped (or differently ordered) network are rejected. For the Gaussian
// head (actor out = 2 act) the prefix is
// "policy:obsnorm;head=gaussian;obs=<in>;act=<out / 2>;hidden=<h>;", so a
// deterministic policy with 2 act outputs never matches it.
uint64_t PolicyLayoutHash(const MlpImpl& actor, PolicyHead head = PolicyHead::kDeterministic);

// The Gaussian head's two halves of y = actor(x) [B, 2 act]: mean [B, act]
// and log_std [B, act] clamped to [kGaussianLogStdMin, kGaussianLogStdMax]
// (a new tensor; differentiable inside the bounds).
inline torch::Tensor GaussianMean(const torch::Tensor& y) { return y.narrow(1, 0, y.size(1) / 2); }
inline torch::Tensor GaussianLogStd(const torch::Tensor& y) {
  return y.narrow(1, y.size(1) / 2, y.size(1) / 2).clamp(kGaussianLogStdMin, kGaussianLogStdMax);
}

// Wraps caller memory as a [rows, cols] float tensor without copying. The
// tensor must only be read (from_blob needs a non-const pointer).
inline torch::Tensor WrapRows(const float* data, int64_t rows, int64_t cols) {
  return torch::from_blob(const_cast<float*>(data), {rows, cols}, torch::kFloat32);
}

}  // namespace dtd3::nn

#endif  // DTD3_COMMON_NN_MLP_H_
