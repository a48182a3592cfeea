// Implements atrem_kernels.h. The helpers are inlined into each clone; the
// loops are written branch-free (ternaries become blends) so that GCC
// vectorises them.
#include "common/perception/atrem_kernels.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define DTD3_ATREM_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define DTD3_ATREM_CLONES
#endif
#define DTD3_ATREM_INLINE inline __attribute__((always_inline))

namespace dtd3::perception::atrem_kernels {
namespace {

// exp(x): x = n ln2 + r with n rounded to nearest (the 1.5 x 2^23 trick),
// ln2 split in two (Cephes' constants) so that r is exact enough, e^r by its
// Taylor polynomial of degree 7 (|r| <= ln2 / 2: truncation < 1e-8), times
// 2^n built from its exponent bits.
DTD3_ATREM_INLINE float Exp(float x) {
  x = x < -87.0f ? -87.0f : x;
  x = x > 88.0f ? 88.0f : x;
  const float shifted = x * 1.44269504088896341f + 12582912.0f;
  const float n = shifted - 12582912.0f;
  float r = x - n * 0.693359375f;
  r = r - n * -2.12194440e-4f;
  float p = 1.0f / 5040.0f;
  p = p * r + 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  const int32_t bits = (static_cast<int32_t>(n) + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}

DTD3_ATREM_INLINE float Sigmoid(float x) { return 1.0f / (1.0f + Exp(-x)); }

// tanh(x) = sign(x) (1 - e) / (1 + e), e = exp(-2 |x|).
DTD3_ATREM_INLINE float Tanh(float x) {
  const float a = x < 0.0f ? -x : x;
  const float e = Exp(-2.0f * a);
  const float t = (1.0f - e) / (1.0f + e);
  return x < 0.0f ? -t : t;
}

// x / 2 (1 + erf(x / sqrt 2)) with erf(z) = 1 - q(s) exp(-z^2) for z >= 0,
// s = 1 / (1 + 0.3275911 z) (A&S 7.1.26); for z < 0, 1 + erf(z) =
// q(s) exp(-z^2) without cancellation.
DTD3_ATREM_INLINE float Gelu(float x) {
  const float z = x * 0.70710678118654752f;
  const float a = z < 0.0f ? -z : z;
  const float s = 1.0f / (1.0f + 0.3275911f * a);
  float q = 1.061405429f;
  q = q * s - 1.453152027f;
  q = q * s + 1.421413741f;
  q = q * s - 0.284496736f;
  q = q * s + 0.254829592f;
  q = q * s * Exp(-a * a);
  const float one_plus_erf = z < 0.0f ? q : 2.0f - q;
  return 0.5f * x * one_plus_erf;
}

// AttentionPool for few tracks (n < 8, shorter than a vector): track by
// track, with scalar loops, which then beat the track-vectorised loops'
// many remainder iterations. Same contract as AttentionPool.
void AttentionPoolFewTracks(int n, int t, int e, int heads, const float* __restrict qkv, float* __restrict pooled,
                            float* __restrict scratch) {
  const int dh = e / heads;
  const size_t tn = static_cast<size_t>(t) * n;
  const float root_dh = std::sqrt(static_cast<float>(dh));
  const float inv_t = 1.0f / static_cast<float>(t);
  float* __restrict p = scratch;  // [t, t]
  float* __restrict mean = p + t * t;  // [t]
  for (int i = 0; i < n; ++i) {
    for (int head = 0; head < heads; ++head) {
      const float* q = qkv + static_cast<size_t>(head) * dh * tn + i;  // (j, s) at j tn + s n
      const float* k = q + static_cast<size_t>(e) * tn;
      const float* v = k + static_cast<size_t>(e) * tn;
      for (int s = 0; s < t; ++s) mean[s] = 0.0f;
      for (int row = 0; row < t; ++row) {
        float* pr = p + row * t;
        for (int s = 0; s < t; ++s) {
          float acc = 0.0f;
          for (int j = 0; j < dh; ++j) acc += q[j * tn + row * n] * k[j * tn + s * n];
          pr[s] = acc / root_dh;
        }
        float max = pr[0];
        for (int s = 1; s < t; ++s) max = pr[s] > max ? pr[s] : max;
        float sum = 0.0f;
        for (int s = 0; s < t; ++s) {
          pr[s] = Exp(pr[s] - max);
          sum += pr[s];
        }
        const float inv_sum = 1.0f / sum;
        for (int s = 0; s < t; ++s) {
          pr[s] *= inv_sum;
          mean[s] += pr[s];
        }
      }
      const float* last = p + (t - 1) * t;
      for (int j = 0; j < dh; ++j) {
        float om = 0.0f, ol = 0.0f;
        for (int s = 0; s < t; ++s) {
          const float vs = v[j * tn + s * n];
          om += mean[s] * inv_t * vs;
          ol += last[s] * vs;
        }
        float* out = pooled + static_cast<size_t>(head * dh + j) * 2 * n + i;
        out[0] = om;
        out[n] = ol;
      }
    }
  }
}

}  // namespace

DTD3_ATREM_CLONES void ExpInPlace(float* __restrict x, int count) {
  for (int i = 0; i < count; ++i) x[i] = Exp(x[i]);
}

DTD3_ATREM_CLONES void GeluInPlace(float* __restrict x, int count) {
  for (int i = 0; i < count; ++i) x[i] = Gelu(x[i]);
}

DTD3_ATREM_CLONES void LstmCell(int n, int h, const float* __restrict gates, size_t gate_stride, float* __restrict cell,
                                float* __restrict hidden, size_t hidden_stride, bool first) {
  if (first) std::memset(cell, 0, sizeof(float) * static_cast<size_t>(n) * h);
  for (int i = 0; i < n; ++i) {
    const float* __restrict g = gates + i * gate_stride;
    float* __restrict c = cell + static_cast<size_t>(i) * h;
    float* __restrict out = hidden + i * hidden_stride;
    for (int j = 0; j < h; ++j) {
      const float next = Sigmoid(g[h + j]) * c[j] + Sigmoid(g[j]) * Tanh(g[2 * h + j]);
      c[j] = next;
      out[j] = Sigmoid(g[3 * h + j]) * Tanh(next);
    }
  }
}

DTD3_ATREM_CLONES void AttentionPool(int n, int t, int e, int heads, const float* __restrict qkv,
                                     float* __restrict pooled, float* __restrict scratch) {
  if (n < 8) return AttentionPoolFewTracks(n, t, e, heads, qkv, pooled, scratch);
  const int dh = e / heads;
  const size_t tn = static_cast<size_t>(t) * n;
  const float root_dh = std::sqrt(static_cast<float>(dh));
  const float inv_t = 1.0f / static_cast<float>(t);
  float* __restrict p = scratch;         // [t (row), t (s), n]
  float* __restrict mean = p + t * tn;   // [t (s), n]: sum over rows of P
  float* __restrict max = mean + tn;     // [n]
  float* __restrict sum = max + n;       // [n]
  for (int head = 0; head < heads; ++head) {
    const float* q = qkv + static_cast<size_t>(head) * dh * tn;
    const float* k = q + static_cast<size_t>(e) * tn;
    const float* v = k + static_cast<size_t>(e) * tn;
    for (size_t x = 0; x < tn; ++x) mean[x] = 0.0f;
    for (int row = 0; row < t; ++row) {
      float* __restrict pr = p + row * tn;  // [s, n]
      for (int s = 0; s < t; ++s) {
        float* __restrict ps = pr + s * n;
        for (int i = 0; i < n; ++i) ps[i] = 0.0f;
        for (int j = 0; j < dh; ++j) {
          const float* __restrict qj = q + j * tn + row * n;
          const float* __restrict kj = k + j * tn + s * n;
          for (int i = 0; i < n; ++i) ps[i] += qj[i] * kj[i];
        }
        for (int i = 0; i < n; ++i) ps[i] = ps[i] / root_dh;
      }
      for (int i = 0; i < n; ++i) max[i] = pr[i];
      for (int s = 1; s < t; ++s) {
        const float* __restrict ps = pr + s * n;
        for (int i = 0; i < n; ++i) max[i] = ps[i] > max[i] ? ps[i] : max[i];
      }
      for (int i = 0; i < n; ++i) sum[i] = 0.0f;
      for (int s = 0; s < t; ++s) {
        float* __restrict ps = pr + s * n;
        for (int i = 0; i < n; ++i) {
          ps[i] = Exp(ps[i] - max[i]);
          sum[i] += ps[i];
        }
      }
      for (int i = 0; i < n; ++i) sum[i] = 1.0f / sum[i];
      for (int s = 0; s < t; ++s) {
        float* __restrict ps = pr + s * n;
        float* __restrict ms = mean + s * n;
        for (int i = 0; i < n; ++i) {
          ps[i] *= sum[i];
          ms[i] += ps[i];
        }
      }
    }
    const float* __restrict last = p + (t - 1) * tn;
    for (int j = 0; j < dh; ++j) {
      float* __restrict om = pooled + static_cast<size_t>(head * dh + j) * 2 * n;
      float* __restrict ol = om + n;
      const float* __restrict vj = v + j * tn;
      for (int i = 0; i < n; ++i) {
        om[i] = 0.0f;
        ol[i] = 0.0f;
      }
      for (int s = 0; s < t; ++s) {
        const float* __restrict ms = mean + s * n;
        const float* __restrict ls = last + s * n;
        const float* __restrict vs = vj + s * n;
        for (int i = 0; i < n; ++i) {
          om[i] += ms[i] * inv_t * vs[i];
          ol[i] += ls[i] * vs[i];
        }
      }
    }
  }
}

}  // namespace dtd3::perception::atrem_kernels
