// SetEncoderForward: the actor's set-encoder policy (nn::PolicyNetwork with
// NetworkKind::kSetEncoder, common/nn/policy.h; the math is network.h's
// header comment) without LibTorch, for inference only. Forward and Sample
// give PolicyNetwork::Forward / Sample's actions up to float32 rounding
// (set_encoder_forward_test.cc measures the difference and the time of
// both) from the same flat parameter vector:
//   obs_mean [D], obs_inv_std [D], static_fc1 W [64, 6], b [64],
//   static_fc2 W [64, 64], b, threat_fc1 W [64, 9|12], b,
//   threat_fc2 W [64, 64], b, head_fc1 W [h, 271], b [h], head_fc2 W [h, h],
//   b, head_fc3 W [out, h], b [out]   (row-major; out = act or 2 act)
// with D = 72 (EGOCENTRIC) or 87 (plus the 15 fused perception values).
//
// The pass, per block of at most kBlockRows states:
//   global g [15]: the normalised columns clamp((raw - mean) inv_std, +-5);
//   static / threat entity features from the RAW rows, only for the present
//     slots (proximity > 0), gathered into one matrix per kind, so each
//     per-entity layer is one cblas_sgemm over every present entity of the
//     block (an absent slot, zeroed and masked out by the torch module,
//     contributes nothing to the pooling, so it is skipped here);
//   masked max and mean pooling (0 for an empty set), then the three head
//     layers, one cblas_sgemm each, and the head's tanh.
//
// Before the first Load the weights are 0 and the normalisation is the
// identity (every action 0).
//
// Threading: not thread-safe (Forward and Sample reuse the object's
// buffers, and Load rewrites the weights); one instance per thread, or a
// lock around every call. Each call runs on the calling thread plus
// whatever threads OpenBLAS is configured to use (the project sets one:
// nn::SetTorchThreads(1), OPENBLAS_NUM_THREADS=1). The buffers grow to
// min(largest batch, kBlockRows) rows (Reserve does it up front); after that
// Forward and Sample allocate nothing, and Load never does.
//
// Torch-free: includes only torch-free headers and links OpenBLAS.
#ifndef DTD3_COMMON_NN_SET_ENCODER_FORWARD_H_
#define DTD3_COMMON_NN_SET_ENCODER_FORWARD_H_

#include <cstddef>
#include <vector>

#include "common/nn/policy.h"
#include "common/nn/policy_layout.h"

namespace dtd3::nn {

class SetEncoderForward {
 public:
  // policy_layout.h's sizes (one definition for both builds); the planner
  // geometry below is network.h's (the test checks it through the outputs
  // against the torch module).
  static constexpr int kWidth = kSetEncoderWidth;
  static constexpr int kGlobalDim = kSetEncoderGlobalDim;
  static constexpr int kStaticFeatures = kSetEncoderStaticFeatures;
  static constexpr int kThreatFeatures = kSetEncoderThreatFeatures;  // 12 with the fused values
  static constexpr int kFusedFeatures = kSetEncoderFusedFeatures;
  static constexpr int kFusedExtraDim = kSetEncoderFusedExtraDim;
  static constexpr int kHeadInputs = kSetEncoderHeadInputs;  // 271
  static constexpr float kRadiiM = 2.0f;
  static constexpr float kVMaxMps = 3.0f;
  static constexpr float kHorizonS = 10.0f;
  static constexpr float kMissScaleM = 10.0f;
  static constexpr float kMissMax = 5.0f;

  // States are processed in blocks of at most this many rows.
  static constexpr int kBlockRows = 64;

  // PolicyParameterCount(state_dim, act_dim, hidden, head, kSetEncoder),
  // computed here without LibTorch: 0 unless state_dim is 72 or 87,
  // act_dim >= 1, hidden >= 1 and the head is known.
  static size_t ParameterCount(int state_dim, int act_dim, int hidden, PolicyHead head);

  // ParameterCount(...) == 0 (a bad dimension or head) is a DTD3_CHECK.
  // Allocates the weights (not the batch buffers: Reserve, or the first
  // Forward).
  SetEncoderForward(int state_dim, int act_dim, int hidden, PolicyHead head = PolicyHead::kDeterministic);

  // Copies the flat vector (PolicyNetwork::FlatParameters' layout, above).
  // n != num_parameters() is a DTD3_CHECK (callers check a bundle's size
  // first, as for PolicyNetwork::LoadFlatParameters). Does not allocate.
  void Load(const float* flat, size_t n);
  void Load(const std::vector<float>& flat) { Load(flat.data(), flat.size()); }

  // states [batch, state_dim] row-major; actions_out [batch, act_dim], each
  // in [-1, 1]: tanh(y) (deterministic head) or tanh(mean) (Gaussian).
  // batch == 0 is a no-op (the pointers are not read); batch < 0 is a
  // DTD3_CHECK.
  void Forward(const float* states, int batch, float* actions_out);

  // Gaussian head only (the deterministic head is a DTD3_CHECK):
  // tanh(mean + exp(clamp(log_std, kGaussianLogStdMin, kGaussianLogStdMax))
  // * eps) with eps = normals [batch, act_dim]. Batch rules as Forward.
  void Sample(const float* states, int batch, const float* normals, float* actions_out);

  // Grows the buffers for min(batch, kBlockRows) rows now.
  void Reserve(int batch);

  int state_dim() const { return state_dim_; }
  int act_dim() const { return act_dim_; }
  int hidden() const { return hidden_; }
  PolicyHead head() const { return head_; }
  bool fused() const { return fused_; }
  size_t num_parameters() const { return params_.size(); }

 private:
  // The head's raw outputs y_ [rows, out_dim_] for `rows` <= kBlockRows states.
  void Block(const float* states, int rows);

  int state_dim_, act_dim_, hidden_, out_dim_, threat_in_;
  PolicyHead head_;
  bool fused_;
  int threat_columns_;  // raw columns read per threat slot: 7, or 10 fused
  int static_index_[3 * kStaticFeatures];
  int threat_index_[5 * (kThreatFeatures - 2 + kFusedFeatures)];

  std::vector<float> params_;
  // Offsets into params_.
  size_t mean_, inv_std_, s1w_, s1b_, s2w_, s2b_, t1w_, t1b_, t2w_, t2b_, h1w_, h1b_, h2w_, h2b_, h3w_, h3b_;

  int capacity_ = 0;                                    // rows the buffers hold
  std::vector<float> statics_, static_h1_, static_h2_;  // [rows x 3, 6 | 64 | 64], present slots only
  std::vector<float> threats_, threat_h1_, threat_h2_;  // [rows x 5, 9|12 | 64 | 64]
  std::vector<int> static_count_, threat_count_;        // present slots per row
  std::vector<float> z_, a1_, a2_, y_;                  // head input [rows, 271], layers [rows, h], [rows, out]
};

}  // namespace dtd3::nn

#endif  // DTD3_COMMON_NN_SET_ENCODER_FORWARD_H_
