// Built with -O3 -fno-math-errno (learner/CMakeLists.txt) so the loop is
// vectorised, sqrt included.
#include "learner/fused_adam.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>

namespace dtd3::learner {
namespace {

void AdamKernel(float* __restrict p, const float* __restrict g, float* __restrict m, float* __restrict v, size_t n,
                float b1, float b2, float bc2_sqrt, float eps, float step_size) {
  const float one_minus_b1 = 1.0f - b1, one_minus_b2 = 1.0f - b2;
  for (size_t i = 0; i < n; ++i) {
    const float gi = g[i];
    const float mi = m[i] * b1 + one_minus_b1 * gi;
    const float vi = v[i] * b2 + one_minus_b2 * gi * gi;
    m[i] = mi;
    v[i] = vi;
    p[i] -= step_size * mi / (std::sqrt(vi) / bc2_sqrt + eps);
  }
}

}  // namespace

FusedAdam::FusedAdam(double lr, std::vector<size_t> sizes) : lr_(lr), sizes_(std::move(sizes)) {
  const size_t total = std::accumulate(sizes_.begin(), sizes_.end(), size_t{0});
  exp_avg_.assign(total, 0.0f);
  exp_avg_sq_.assign(total, 0.0f);
}

void FusedAdam::Step(const std::vector<float*>& params, const std::vector<const float*>& grads) {
  if (params.size() != sizes_.size() || grads.size() != sizes_.size()) {
    std::fprintf(stderr, "FusedAdam::Step: %zu params, %zu grads, %zu buffers\n", params.size(), grads.size(),
                 sizes_.size());
    std::abort();  // internal invariant: the caller built us from the same list
  }
  ++steps_;
  const double bias_correction1 = 1.0 - std::pow(kBeta1, static_cast<double>(steps_));
  const double bias_correction2 = 1.0 - std::pow(kBeta2, static_cast<double>(steps_));
  const auto step_size = static_cast<float>(lr_ / bias_correction1);
  const auto bc2_sqrt = static_cast<float>(std::sqrt(bias_correction2));
  size_t offset = 0;
  for (size_t i = 0; i < sizes_.size(); ++i) {
    AdamKernel(params[i], grads[i], exp_avg_.data() + offset, exp_avg_sq_.data() + offset, sizes_[i],
               static_cast<float>(kBeta1), static_cast<float>(kBeta2), bc2_sqrt, static_cast<float>(kEps), step_size);
    offset += sizes_[i];
  }
}

}  // namespace dtd3::learner
