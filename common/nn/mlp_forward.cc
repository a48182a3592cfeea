#include "common/nn/mlp_forward.h"

#include <cblas.h>
#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "common/nn/obs_normalizer.h"
#include "common/util/check.h"

namespace dtd3::nn {
namespace {

// out [rows, n] = x [rows, k] w^T + b with w [n, k] row-major (a Linear's
// weight), then ReLU if asked.
void Linear(const float* x, int rows, int k, const float* w, const float* b, int n, bool relu, float* out) {
  for (int r = 0; r < rows; ++r) std::memcpy(out + static_cast<size_t>(r) * n, b, sizeof(float) * n);
  cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, rows, n, k, 1.0f, x, k, w, k, 1.0f, out, n);
  if (relu) {
    // Branch-free, so it vectorises (-O3, CMakeLists.txt): a branch per value
    // mispredicts on random signs and cost a third of the forward.
    const size_t count = static_cast<size_t>(rows) * n;
    for (size_t i = 0; i < count; ++i) out[i] = out[i] < 0.0f ? 0.0f : out[i];
  }
}

}  // namespace

void MlpScratch::Reserve(const MlpPolicyDims& dims, int batch) {
  const size_t rows = static_cast<size_t>(std::max(batch, 0));
  auto grow = [](std::vector<float>* v, size_t n) {
    if (v->size() < n) v->resize(n);
  };
  grow(&x, rows * dims.obs_dim);
  grow(&h1, rows * dims.hidden);
  grow(&h2, rows * dims.hidden);
  grow(&y, rows * dims.out_dim());
}

const float* MlpPolicyOutput(const MlpPolicyDims& dims, const float* flat, const float* obs, int batch,
                             MlpScratch* scratch) {
  const int d = dims.obs_dim, h = dims.hidden, out = dims.out_dim();
  scratch->Reserve(dims, batch);
  const float* mean = flat;
  const float* inv_std = flat + d;
  const float* w1 = inv_std + d;
  const float* b1 = w1 + static_cast<size_t>(h) * d;
  const float* w2 = b1 + h;
  const float* b2 = w2 + static_cast<size_t>(h) * h;
  const float* w3 = b2 + h;
  const float* b3 = w3 + static_cast<size_t>(out) * h;
  float* x = scratch->x.data();
  for (int r = 0; r < batch; ++r) {
    const float* in = obs + static_cast<size_t>(r) * d;
    float* row = x + static_cast<size_t>(r) * d;
    // max then min with the value first, so a NaN stays NaN (as torch's clamp).
    for (int j = 0; j < d; ++j)
      row[j] = std::min(std::max((in[j] - mean[j]) * inv_std[j], -kObsNormClip), kObsNormClip);
  }
  Linear(x, batch, d, w1, b1, h, /*relu=*/true, scratch->h1.data());
  Linear(scratch->h1.data(), batch, h, w2, b2, h, /*relu=*/true, scratch->h2.data());
  Linear(scratch->h2.data(), batch, h, w3, b3, out, /*relu=*/false, scratch->y.data());
  return scratch->y.data();
}

void MlpPolicyForward(const MlpPolicyDims& dims, const float* flat, const float* obs, int batch,
                      const float* standard_normals, MlpScratch* scratch, float* actions_out) {
  DTD3_CHECK(batch >= 0) << "PolicyNetwork forward batch (" + std::to_string(batch) + ") must be >= 0";
  const bool gaussian = dims.head == PolicyHead::kGaussian;
  DTD3_CHECK(gaussian || standard_normals == nullptr)
      << "PolicyNetwork::Sample needs the Gaussian head; this policy is deterministic";
  if (batch == 0) return;
  const float* y = MlpPolicyOutput(dims, flat, obs, batch, scratch);
  const int act = dims.act_dim, out = dims.out_dim();
  for (int r = 0; r < batch; ++r) {
    const float* yr = y + static_cast<size_t>(r) * out;
    float* a = actions_out + static_cast<size_t>(r) * act;
    if (standard_normals == nullptr) {
      for (int j = 0; j < act; ++j) a[j] = std::tanh(yr[j]);  // y, or the Gaussian head's mean
      continue;
    }
    const float* eps = standard_normals + static_cast<size_t>(r) * act;
    for (int j = 0; j < act; ++j) {
      const float log_std = std::min(std::max(yr[act + j], kGaussianLogStdMin), kGaussianLogStdMax);
      // mean + std * eps, as the learner computes it (eps = 0 gives tanh(mean) bit for bit).
      a[j] = std::tanh(yr[j] + std::exp(log_std) * eps[j]);
    }
  }
}

void SetOpenBlasThreads(int n) {
  using SetBlasThreads = void (*)(int);
  if (auto* set_blas = reinterpret_cast<SetBlasThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) {
    set_blas(n);
  }
}

}  // namespace dtd3::nn
