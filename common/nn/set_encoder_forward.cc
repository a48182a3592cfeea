// set_encoder_forward.h: the set-encoder policy's forward without LibTorch.
#include "common/nn/set_encoder_forward.h"

#include <cblas.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "common/env/types.h"
#include "common/nn/obs_normalizer.h"
#include "common/util/check.h"

namespace dtd3::nn {
namespace {

static_assert(env::kStaticSlots == 3 && env::kDynamicSlots == 5, "the index tables assume 3 + 5 slots");
static_assert(SetEncoderForward::kFusedExtraDim == 3 * env::kDynamicSlots, "future positions (2), confidence");

constexpr int kStaticSlots = env::kStaticSlots;
constexpr int kThreatSlots = env::kDynamicSlots;
constexpr int kWidth = SetEncoderForward::kWidth;
constexpr int kHeadInputs = SetEncoderForward::kHeadInputs;

// The global features' columns of the normalised state (network.cc's table):
// UAV position, velocity, goal position, distance, direction (0..8), heading
// cos, sin, ego goal direction, ego velocity.
constexpr int kGlobalColumns[SetEncoderForward::kGlobalDim] = {0,
                                                               1,
                                                               2,
                                                               3,
                                                               4,
                                                               5,
                                                               6,
                                                               7,
                                                               8,
                                                               env::kObsHeading,
                                                               env::kObsHeading + 1,
                                                               env::kObsEgoGoalDir,
                                                               env::kObsEgoGoalDir + 1,
                                                               env::kObsEgoVel,
                                                               env::kObsEgoVel + 1};
static_assert(env::kObsStatic == 9 && env::kObsEgoGoalDir + 4 == env::kObsEgoStatic, "global columns");

// y [n, out] = x [n, in] W^T + b (W [out, in] row-major), then ReLU if
// `relu`. As torch's addmm: the bias is the GEMM's C with beta 1.
void Dense(const float* x, int n, int in, const float* w, const float* b, int out, float* y, bool relu) {
  for (int r = 0; r < n; ++r) std::copy(b, b + out, y + static_cast<size_t>(r) * out);
  cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, n, out, in, 1.0f, x, in, w, in, 1.0f, y, out);
  if (relu) {
    const size_t m = static_cast<size_t>(n) * out;
    for (size_t i = 0; i < m; ++i) y[i] = std::max(y[i], 0.0f);
  }
}

// Masked max and mean of each row's `count[r]` consecutive embeddings of h
// [sum count, kWidth] into z's row r at `offset` (max) and offset + kWidth
// (mean); 0 for an empty set. h >= 0 (ReLU), as the torch module's max over
// h * mask assumes.
void Pool(const float* h, const int* count, int rows, float* z, int offset) {
  for (int r = 0; r < rows; ++r) {
    float* mx = z + static_cast<size_t>(r) * kHeadInputs + offset;
    float* mean = mx + kWidth;
    const int c = count[r];
    if (c == 0) {
      std::fill(mx, mx + 2 * kWidth, 0.0f);
      continue;
    }
    std::copy(h, h + kWidth, mx);
    std::copy(h, h + kWidth, mean);
    for (int e = 1; e < c; ++e) {
      const float* he = h + static_cast<size_t>(e) * kWidth;
      for (int k = 0; k < kWidth; ++k) {
        mx[k] = std::max(mx[k], he[k]);
        mean[k] += he[k];
      }
    }
    const float n = static_cast<float>(c);
    for (int k = 0; k < kWidth; ++k) mean[k] /= n;
    h += static_cast<size_t>(c) * kWidth;
  }
}

}  // namespace

size_t SetEncoderForward::ParameterCount(int state_dim, int act_dim, int hidden, PolicyHead head) {
  if (head != PolicyHead::kDeterministic && head != PolicyHead::kGaussian) return 0;
  // Bounds that keep the GEMM sizes in int.
  if (act_dim > (1 << 20) || hidden > (1 << 14)) return 0;
  return static_cast<size_t>(PolicyParameterCount(state_dim, act_dim, hidden, head, NetworkKind::kSetEncoder));
}

SetEncoderForward::SetEncoderForward(int state_dim, int act_dim, int hidden, PolicyHead head)
    : state_dim_(state_dim),
      act_dim_(act_dim),
      hidden_(hidden),
      out_dim_(head == PolicyHead::kGaussian ? 2 * act_dim : act_dim),
      threat_in_(kThreatFeatures + (state_dim == env::kObsDimEgocentric ? 0 : kFusedFeatures)),
      head_(head),
      fused_(state_dim == env::kObsDimEgocentric + kFusedExtraDim),
      threat_columns_(kThreatFeatures - 2 + (fused_ ? kFusedFeatures : 0)) {
  const size_t n = ParameterCount(state_dim, act_dim, hidden, head);
  DTD3_CHECK(n > 0) << "SetEncoderForward: state_dim " + std::to_string(state_dim) + " (72 or 87), act_dim " +
                           std::to_string(act_dim) + ", hidden " + std::to_string(hidden) + ", head " +
                           std::to_string(static_cast<int>(head)) + " is not a set-encoder policy";
  for (int i = 0; i < kStaticSlots; ++i) {
    const int ego = env::kObsEgoStatic + env::kEgoStaticStride * i;
    const int cols[kStaticFeatures] = {
        ego, ego + 1, ego + 2, env::kObsStatic + 2 * i, env::kObsStatic + 2 * i + 1, env::kObsStaticRadius + i};
    std::copy(cols, cols + kStaticFeatures, static_index_ + kStaticFeatures * i);
  }
  const int d = env::kObsDimEgocentric;
  for (int j = 0; j < kThreatSlots; ++j) {
    const int ego = env::kObsEgoDynamic + env::kEgoDynamicStride * j;
    int* cols = threat_index_ + threat_columns_ * j;
    const int base[7] = {
        ego, ego + 1, ego + 2, ego + 3, ego + 4, env::kObsDynamic + 2 * j, env::kObsDynamic + 2 * j + 1};
    std::copy(base, base + 7, cols);
    if (fused_) {
      cols[7] = d + 2 * j;
      cols[8] = d + 2 * j + 1;
      cols[9] = d + 2 * kThreatSlots + j;
    }
  }
  // Offsets, in the flat order.
  size_t o = 0;
  auto take = [&o](size_t count) {
    const size_t at = o;
    o += count;
    return at;
  };
  const size_t w = kWidth, h = static_cast<size_t>(hidden), sd = static_cast<size_t>(state_dim);
  mean_ = take(sd);
  inv_std_ = take(sd);
  s1w_ = take(w * kStaticFeatures);
  s1b_ = take(w);
  s2w_ = take(w * w);
  s2b_ = take(w);
  t1w_ = take(w * static_cast<size_t>(threat_in_));
  t1b_ = take(w);
  t2w_ = take(w * w);
  t2b_ = take(w);
  h1w_ = take(h * kHeadInputs);
  h1b_ = take(h);
  h2w_ = take(h * h);
  h2b_ = take(h);
  h3w_ = take(static_cast<size_t>(out_dim_) * h);
  h3b_ = take(static_cast<size_t>(out_dim_));
  DTD3_CHECK(o == n) << "SetEncoderForward: parameter offsets";
  params_.assign(n, 0.0f);
  std::fill(params_.begin() + static_cast<std::ptrdiff_t>(inv_std_),
            params_.begin() + static_cast<std::ptrdiff_t>(inv_std_ + sd), 1.0f);
}

void SetEncoderForward::Load(const float* flat, size_t n) {
  DTD3_CHECK(n == params_.size()) << "SetEncoderForward: flat parameter vector has " + std::to_string(n) +
                                         " floats, the policy needs " + std::to_string(params_.size());
  std::copy(flat, flat + n, params_.begin());
}

void SetEncoderForward::Reserve(int batch) {
  const int rows = std::min(batch, kBlockRows);
  if (rows <= capacity_) return;
  const size_t r = static_cast<size_t>(rows);
  statics_.resize(r * kStaticSlots * kStaticFeatures);
  static_h1_.resize(r * kStaticSlots * kWidth);
  static_h2_.resize(r * kStaticSlots * kWidth);
  threats_.resize(r * kThreatSlots * static_cast<size_t>(threat_in_));
  threat_h1_.resize(r * kThreatSlots * kWidth);
  threat_h2_.resize(r * kThreatSlots * kWidth);
  static_count_.resize(r);
  threat_count_.resize(r);
  z_.resize(r * kHeadInputs);
  a1_.resize(r * static_cast<size_t>(hidden_));
  a2_.resize(r * static_cast<size_t>(hidden_));
  y_.resize(r * static_cast<size_t>(out_dim_));
  capacity_ = rows;
}

void SetEncoderForward::Block(const float* states, int rows) {
  const float* p = params_.data();
  const float* mean = p + mean_;
  const float* inv_std = p + inv_std_;
  const int sd = state_dim_, tin = threat_in_, tcols = threat_columns_;
  int ns = 0, nt = 0;  // present static and threat entities of the block
  for (int r = 0; r < rows; ++r) {
    const float* s = states + static_cast<size_t>(r) * sd;
    float* z = z_.data() + static_cast<size_t>(r) * kHeadInputs;
    for (int k = 0; k < kGlobalDim; ++k) {
      const int c = kGlobalColumns[k];
      z[k] = std::clamp((s[c] - mean[c]) * inv_std[c], -kObsNormClip, kObsNormClip);
    }
    int count = 0;
    for (int i = 0; i < kStaticSlots; ++i) {
      const int* cols = static_index_ + kStaticFeatures * i;
      if (!(s[cols[2]] > 0.0f)) continue;  // proximity
      float* f = statics_.data() + static_cast<size_t>(ns + count) * kStaticFeatures;
      for (int k = 0; k < kStaticFeatures; ++k) f[k] = s[cols[k]];
      ++count;
    }
    static_count_[r] = count;
    ns += count;
    count = 0;
    for (int j = 0; j < kThreatSlots; ++j) {
      const int* cols = threat_index_ + tcols * j;
      const float proximity = s[cols[2]];
      if (!(proximity > 0.0f)) continue;
      float* f = threats_.data() + static_cast<size_t>(nt + count) * tin;
      for (int k = 0; k < tcols; ++k) f[k] = s[cols[k]];
      // Constant-velocity closest approach in the body frame (network.cc's
      // ThreatFeatures, the same float operations in the same order).
      const float distance = std::max(
          std::log(std::max(proximity, 1e-12f)) * -static_cast<float>(env::kEgoProximityScaleM) + kRadiiM, 0.0f);
      const float px = f[0] * distance, py = f[1] * distance;
      const float vx = f[3] * kVMaxMps, vy = f[4] * kVMaxMps;
      const float t = std::clamp(-(px * vx + py * vy) / ((vx * vx + vy * vy) + 1e-6f), 0.0f, kHorizonS);
      const float mx = px + vx * t, my = py + vy * t;
      const float miss = std::sqrt(mx * mx + my * my);
      f[tcols] = t / kHorizonS;
      f[tcols + 1] = std::min(miss / kMissScaleM, kMissMax);
      ++count;
    }
    threat_count_[r] = count;
    nt += count;
  }
  if (ns > 0) {
    Dense(statics_.data(), ns, kStaticFeatures, p + s1w_, p + s1b_, kWidth, static_h1_.data(), true);
    Dense(static_h1_.data(), ns, kWidth, p + s2w_, p + s2b_, kWidth, static_h2_.data(), true);
  }
  if (nt > 0) {
    Dense(threats_.data(), nt, tin, p + t1w_, p + t1b_, kWidth, threat_h1_.data(), true);
    Dense(threat_h1_.data(), nt, kWidth, p + t2w_, p + t2b_, kWidth, threat_h2_.data(), true);
  }
  Pool(static_h2_.data(), static_count_.data(), rows, z_.data(), kGlobalDim);
  Pool(threat_h2_.data(), threat_count_.data(), rows, z_.data(), kGlobalDim + 2 * kWidth);
  Dense(z_.data(), rows, kHeadInputs, p + h1w_, p + h1b_, hidden_, a1_.data(), true);
  Dense(a1_.data(), rows, hidden_, p + h2w_, p + h2b_, hidden_, a2_.data(), true);
  Dense(a2_.data(), rows, hidden_, p + h3w_, p + h3b_, out_dim_, y_.data(), false);
}

void SetEncoderForward::Forward(const float* states, int batch, float* actions_out) {
  DTD3_CHECK(batch >= 0) << "SetEncoderForward::Forward batch (" + std::to_string(batch) + ") must be >= 0";
  Reserve(batch);
  for (int b0 = 0; b0 < batch; b0 += kBlockRows) {
    const int rows = std::min(kBlockRows, batch - b0);
    Block(states + static_cast<size_t>(b0) * state_dim_, rows);
    float* out = actions_out + static_cast<size_t>(b0) * act_dim_;
    for (int r = 0; r < rows; ++r) {
      const float* y = y_.data() + static_cast<size_t>(r) * out_dim_;  // the mean first for the Gaussian head
      for (int k = 0; k < act_dim_; ++k) out[static_cast<size_t>(r) * act_dim_ + k] = std::tanh(y[k]);
    }
  }
}

void SetEncoderForward::Sample(const float* states, int batch, const float* normals, float* actions_out) {
  DTD3_CHECK(head_ == PolicyHead::kGaussian)
      << "SetEncoderForward::Sample needs the Gaussian head; this policy is deterministic";
  DTD3_CHECK(batch >= 0) << "SetEncoderForward::Sample batch (" + std::to_string(batch) + ") must be >= 0";
  Reserve(batch);
  for (int b0 = 0; b0 < batch; b0 += kBlockRows) {
    const int rows = std::min(kBlockRows, batch - b0);
    Block(states + static_cast<size_t>(b0) * state_dim_, rows);
    for (int r = 0; r < rows; ++r) {
      const size_t row = static_cast<size_t>(b0 + r) * act_dim_;
      const float* y = y_.data() + static_cast<size_t>(r) * out_dim_;
      for (int k = 0; k < act_dim_; ++k) {
        const float log_std = std::clamp(y[act_dim_ + k], kGaussianLogStdMin, kGaussianLogStdMax);
        actions_out[row + k] = std::tanh(y[k] + std::exp(log_std) * normals[row + k]);
      }
    }
  }
}

}  // namespace dtd3::nn
