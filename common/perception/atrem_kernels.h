// The elementwise and per-track kernels of AtremInference
// (atrem_inference.h), in a translation unit of their own: compiled with
// -O3 -fno-trapping-math so that their loops vectorise, and on x86-64 in
// two versions (x86-64-v3, that is AVX2 + FMA, and the baseline) chosen
// once at load time by the CPU (GCC target_clones). They use no Eigen and
// no standard-library templates, so nothing compiled for one instruction
// set can be linked into code meant for the other.
//
// Accuracy against the exact functions, in float32: exp relative error
// about 2e-7 on [-87, 88] (below -87 it returns exp(-87) ~ 1.6e-38);
// sigmoid and tanh absolute error about 2e-7; erf in GELU absolute error
// below 1.5e-7 (Abramowitz and Stegun 7.1.26). None allocates.
#ifndef DTD3_COMMON_PERCEPTION_ATREM_KERNELS_H_
#define DTD3_COMMON_PERCEPTION_ATREM_KERNELS_H_

#include <cstddef>

namespace dtd3::perception::atrem_kernels {

// x = exp(x), count values.
void ExpInPlace(float* x, int count);

// x = x / 2 (1 + erf(x / sqrt 2)), count values (GELU, torch's default form).
void GeluInPlace(float* x, int count);

// One LSTM time step of one direction for n rows. Row i reads its gate
// pre-activations gates + i gate_stride, [i, f, g, o] of h values each
// (PyTorch's order, input and recurrent products and both biases already
// summed), updates its cell cell + i h (h values; treated as 0 when
// `first`) and writes its output hidden + i hidden_stride (h values):
//   c = sigmoid(f) c + sigmoid(i) tanh(g),  out = sigmoid(o) tanh(c).
void LstmCell(int n, int h, const float* gates, size_t gate_stride, float* cell, float* hidden, size_t hidden_stride,
              bool first);

// Self-attention of n tracks, pooled, feature-major: qkv is [3e, t n],
// element (f, s n + i) = feature f of track i at step s; rows 0..e-1 are q,
// e..2e-1 k, 2e..3e-1 v, and head k owns rows k dh .. (k + 1) dh - 1 of
// each (dh = e / heads). Per track and head P = softmax(q k^T / sqrt(dh))
// [t, t]; writes pooled [e, 2n]: column i = (mean_t P) v = mean_t(P v) of
// track i, column n + i = the last row of P v. Loops run over the tracks
// innermost (below 8 tracks, track by track). scratch: at least
// AttentionScratchFloats(n, t) floats.
void AttentionPool(int n, int t, int e, int heads, const float* qkv, float* pooled, float* scratch);
inline size_t AttentionScratchFloats(int n, int t) {
  return static_cast<size_t>(t + 2) * t * n + 2 * static_cast<size_t>(n);
}

}  // namespace dtd3::perception::atrem_kernels

#endif  // DTD3_COMMON_PERCEPTION_ATREM_KERNELS_H_
