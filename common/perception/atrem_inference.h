// AtremInference: ATREM's forward pass (atrem.h gives the math) without
// LibTorch, for inference only: the same outputs as the torch module's
// forward up to float32 rounding (atrem_inference_test.cc measures the
// difference), several times faster, and allocation-free once warmed up.
//
// Built from an AtremShape and the flat parameter vector in
// AtremPredictor::FlatParameters order (ParameterNames() below lists it:
// gate first, then the modules in registration order). AtremPredictor keeps
// one and refreshes it when its torch weights change, so its Forward runs
// this path; the torch module stays for training and as the reference.
//
// Batching: every dense layer is one cblas_sgemm over all n tracks (the
// embedding and the LSTM input projection over all n x T steps at once; per
// time step only the recurrent [n, H] x [H, 4H] product per direction, with
// the gate nonlinearities fused after it). Attention works on q, k, v
// transposed (features x steps x tracks) and vectorises across tracks;
// attn_out_proj is applied to the temporal mean and the
// last step only, as in the torch module. GELU in its erf form, LayerNorm
// eps 1e-5, LSTM gate order i, f, g, o: PyTorch's definitions; exp, tanh,
// sigmoid and erf are vectorised approximations accurate to ~2e-7
// (atrem_kernels.h), below float32 rounding of the outputs.
//
// Threading: not thread-safe (Forward reuses its buffers); one instance per
// thread. It runs on the calling thread plus whatever threads OpenBLAS is
// configured to use: the project sets one (nn::SetTorchThreads(1),
// OPENBLAS_NUM_THREADS=1). Buffers grow to the largest n seen (up to
// kBlockTracks); after that Forward allocates nothing.
#ifndef DTD3_COMMON_PERCEPTION_ATREM_INFERENCE_H_
#define DTD3_COMMON_PERCEPTION_ATREM_INFERENCE_H_

#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/perception/atrem.h"
#include "common/perception/atrem_input.h"

namespace dtd3::perception {

class AtremInference {
 public:
  // (name, float count) of every parameter tensor, in flat order
  // (atrem_layout.h's list); the names are those of
  // AtremPredictor::ParameterNames.
  static std::vector<std::pair<std::string, size_t>> ParameterLayout(const AtremShape& shape);
  static size_t NumParameters(const AtremShape& shape);  // AtremParameterCount (no allocation)

  // *inference with the weights `flat` (NumParameters(shape) floats): built
  // on the first call, loaded into the existing one after that (no
  // allocation then). AtremPredictor's refresh after its weights changed.
  static AtremInference& LoadOrBuild(const AtremShape& shape, const std::vector<float>& flat,
                                     std::unique_ptr<AtremInference>* inference);
  // FLOPs of one track's forward on this path, counted from the shapes
  // (one multiply-add = 2 FLOPs; nonlinearities, normalisation and bias
  // additions not counted):
  //   2 T (6 d + d^2)          embedding fc1, fc2
  // + 2 T x 2 (4H d + 4H H)    BiLSTM input and recurrent products, both directions
  // + 2 T x 3 E^2              attention in_proj (q, k, v)
  // + 2 T^2 E + 2 x 2 T E      scores; mean and last probability rows times V
  // + 2 x 2 E^2                out_proj on the mean and the last row
  // + 2 (E d + 3 d)            head
  // (~0.63 MFLOP at the defaults T = 10, d = 32, H = 32, E = 64).
  static double FlopsPerTrack(const AtremShape& shape);

  // A bad shape (AtremShape::Check) or n != NumParameters(shape) is a
  // DTD3_CHECK.
  AtremInference(const AtremShape& shape, const float* flat, size_t n);
  AtremInference(const AtremShape& shape, const std::vector<float>& flat)
      : AtremInference(shape, flat.data(), flat.size()) {}

  // Replaces the weights (same shape). n must be NumParameters(shape()) (a
  // DTD3_CHECK). Does not allocate.
  void LoadFlatParameters(const float* flat, size_t n);

  // The contract of AtremPredictor::Forward: inputs [n, T x 6] row-major,
  // every output pointer non-null; n == 0 is a no-op; n < 0 or a null
  // pointer is a DTD3_CHECK.
  void Forward(const float* inputs, int n, const AtremOutputs& out);

  // Forward runs blocks of at most this many tracks, so that the buffers
  // (~10 KB per track) stay in a core's L2 cache.
  static constexpr int kBlockTracks = 64;

  // Grows the buffers for min(n, kBlockTracks) tracks now (Forward does it
  // on demand).
  void Reserve(int n);

  const AtremShape& shape() const { return shape_; }

 private:
  void ForwardBlock(const float* inputs, int n, const AtremOutputs& out);  // n <= capacity_
  AtremShape shape_;
  int t_, d_, h_, e_, heads_, dh_;
  double skip_scale_;
  // Weights, row-major [out, in] as in the flat vector unless noted.
  std::vector<float> gate_;            // sigmoid(gate) [E]
  std::vector<float> w1_, b1_;         // [d, 6]
  std::vector<float> ln_w_, ln_b_;     // [d]
  std::vector<float> w2_, b2_;         // [d, d]
  std::vector<float> w_ih_, b_gates_;  // [8H, d] forward rows then reverse; b_ih + b_hh [8H]
  std::vector<float> w_hh_[2];         // [4H, H] per direction
  std::vector<float> w_in_, b_in_;     // [3E, E]
  std::vector<float> w_out_, b_out_;   // [E, E]
  std::vector<float> w3_, b3_;         // [d, E]
  std::vector<float> w4_, b4_;         // [3, d]
  // Buffers for `capacity_` tracks (<= kBlockTracks).
  int capacity_ = 0;
  std::vector<float> steps_, embed_, z_, gates_, hidden_, cell_, qkv_, scores_, pooled_, attended_, fused_, head_, y_;
};

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_ATREM_INFERENCE_H_
