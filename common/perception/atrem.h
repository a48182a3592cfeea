// AtremPredictor: the paper's ATREM network, predicting where each threat
// track will be h steps ahead, with a torch-free interface (LibTorch stays
// in atrem.cc; docs/PERCEPTION.md, "ATREM"). A second implementation,
// atrem_lean.cc (library dtd3_atrem_lean, linked instead of dtd3_atrem by a
// lean actor), holds the weights as the flat vector and has no LibTorch:
// Forward only (TorchForward is a DTD3_CHECK there, and there is no
// AtremTrainer). Both take the layout from atrem_layout.h.
//
// For one track, input X [T, 6] (atrem_input.h: filtered [p, v, a] relative
// to the anchor p_T, normalised by fixed scales):
//   z_t = W2 GELU(LayerNorm(W1 x_t + b1)) + b2          t = 1..T, width d
//   H   = BiLSTM(Z)                                     [T, E], E = 2 x lstm_hidden
//   A   = MultiHeadSelfAttention(H)                     [T, E], heads | E
//   F   = sigmoid(g) * mean_t(A) + (1 - sigmoid(g)) * A_T   g in R^E, learnt
//   [u, s] = W4 GELU(W3 F + b3) + b4                    u in R^2, s in R
//   displacement = S_d u + v_T h dt                     metres
//   sigma        = S_d exp(s / 2)                       metres, per axis
//   confidence   = exp(-sigma / sigma_ref)
// with S_d = kAtremDisplacementScaleM and v_T the latest filtered velocity
// (read back from X). The head predicts a correction of constant-velocity
// extrapolation, a fixed skip without parameters; at initialisation the
// correction is close to 0. The log-variance s is one value: an isotropic
// Gaussian N(displacement, sigma^2 I2), so sigma is comparable to the
// filter's per-axis RMS std (PagKalmanFilter's position_std_m); s is
// clamped to [kMinLogVar, kMaxLogVar].
//
// Flat parameters: every parameter as float32, in the order of
// ParameterNames(): gate first (the root module's own parameter), then the
// modules in registration order: embed_fc1, embed_norm, embed_fc2, lstm
// (weight_ih_l0, weight_hh_l0, bias_ih_l0, bias_hh_l0, then the same with
// _reverse), attn_in_proj (q, k, v rows stacked), attn_out_proj, head_fc1,
// head_fc2; each .weight row-major [out, in], then .bias
// (atrem_layout.h spells it out).
// LayoutHash covers the shape (sizes, h, dt, the input
// scales) and every name and tensor shape, so a receiver can reject weights
// of another layout before loading them.
//
// Forward runs the torch-free AtremInference (atrem_inference.h), whose
// weights are copied from the torch module on the first Forward after they
// changed (LoadFlatParameters, AtremTrainer::Step); after that warm-up a
// Forward allocates nothing. TorchForward runs the LibTorch module under
// c10::InferenceMode, the reference the fast path is tested against.
// About 0.63 MFLOP per track at the defaults
// (AtremInference::FlopsPerTrack).
//
// Threading: not thread-safe (Forward reuses internal buffers); one
// instance per thread. The constructor does not touch global thread
// settings: call nn::SetTorchThreads (common/nn/policy.h) once at process
// start (it sets OpenBLAS's threads too, which the fast path uses).
#ifndef DTD3_COMMON_PERCEPTION_ATREM_H_
#define DTD3_COMMON_PERCEPTION_ATREM_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/perception/atrem_input.h"

namespace dtd3::perception {

// Caller-owned outputs of one Forward over n tracks.
struct AtremOutputs {
  float* displacement_m = nullptr;  // [n, 2] from the anchor
  float* sigma_m = nullptr;         // [n] per-axis std of the displacement
  float* confidence = nullptr;      // [n] in (0, 1]
};

class AtremPredictor {
 public:
  static constexpr double kMinLogVar = -12.0;  // sigma >= S_d e^-6 (1 cm)
  static constexpr double kMaxLogVar = 6.0;    // sigma <= S_d e^3 (80 m)

  // A bad shape is a DTD3_CHECK (AtremShape::Check).
  // Initial weights are drawn from a private generator seeded with `seed`
  // (no global RNG state is touched).
  explicit AtremPredictor(const AtremShape& shape, uint64_t seed = 1);
  ~AtremPredictor();
  AtremPredictor(AtremPredictor&&) noexcept;
  AtremPredictor& operator=(AtremPredictor&&) noexcept;
  AtremPredictor(const AtremPredictor&) = delete;
  AtremPredictor& operator=(const AtremPredictor&) = delete;

  // inputs: [n, T x 6] row-major (AtremHistory::Encode rows), read in
  // place. Every pointer of `out` must be non-null. n == 0 is a no-op; n < 0
  // or a null pointer is a DTD3_CHECK.
  void Forward(const float* inputs, int n, const AtremOutputs& out);
  // The same through the LibTorch module (same contract; allocates). Equal
  // to Forward up to float32 rounding (atrem_inference_test.cc).
  void TorchForward(const float* inputs, int n, const AtremOutputs& out);

  std::vector<float> FlatParameters() const;
  // The same into *out (resized; no allocation once it has the capacity).
  void FlatParametersInto(std::vector<float>* out) const;
  // n must be num_parameters() (a DTD3_CHECK).
  void LoadFlatParameters(const float* flat, size_t n);
  void LoadFlatParameters(const std::vector<float>& flat) { LoadFlatParameters(flat.data(), flat.size()); }
  size_t num_parameters() const;
  uint64_t LayoutHash() const;
  std::vector<std::string> ParameterNames() const;

  const AtremShape& shape() const;

 private:
  friend class AtremTrainer;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_ATREM_H_
