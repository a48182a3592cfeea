// MlpPolicyForward: the MLP PolicyNetwork's forward pass (policy.h gives the
// math and the flat layout) straight over its flat parameter vector, without
// LibTorch: the torch-free PolicyNetwork (policy_lean.cc) runs it, and
// policy_layout_test.cc checks it against the LibTorch PolicyNetwork (max
// |difference| of the actions <= 1e-5).
//
// Batching: each Linear is one cblas_sgemm over all batch rows (OpenBLAS,
// as LibTorch uses on this platform), its bias copied into the output rows
// first and the ReLU applied in place after it. The normalisation is
// PolicyNetwork's: clamp((obs - mean) * inv_std, +-kObsNormClip), in
// float32 in the same order as the torch build. tanh and exp are libm's
// float versions (torch's vectorised ones differ by an ulp or two).
//
// The buffers are the caller's MlpScratch: it grows to the largest batch
// seen, after which a call allocates nothing. One scratch per concurrent
// caller (it is written by every call); the flat vector is only read, so
// several callers may share it.
#ifndef DTD3_COMMON_NN_MLP_FORWARD_H_
#define DTD3_COMMON_NN_MLP_FORWARD_H_

#include <cstddef>
#include <vector>

#include "common/nn/policy.h"

namespace dtd3::nn {

struct MlpPolicyDims {
  int obs_dim = 0;
  int act_dim = 0;  // the action's size; the Gaussian head's network has 2 act_dim outputs
  int hidden = 0;
  PolicyHead head = PolicyHead::kDeterministic;

  int out_dim() const { return head == PolicyHead::kGaussian ? 2 * act_dim : act_dim; }
};

// The activations of one batch: normalised input, both hidden layers and
// the network's output.
struct MlpScratch {
  // Grows the buffers to `batch` rows of `dims` (no allocation when they
  // are large enough already).
  void Reserve(const MlpPolicyDims& dims, int batch);
  std::vector<float> x, h1, h2, y;
};

// y [batch, out_dim] = the MLP's raw output on the normalised obs
// [batch, obs_dim] (before the head), for `flat` in policy.h's layout
// (PolicyParameterCount(dims) floats: obs_mean, obs_inv_std, fc1..fc3).
// Returns a pointer into `scratch` (valid until its next use). batch >= 1.
const float* MlpPolicyOutput(const MlpPolicyDims& dims, const float* flat, const float* obs, int batch,
                             MlpScratch* scratch);

// actions_out [batch, act_dim] = PolicyNetwork::Forward (standard_normals
// null: tanh(y), or the Gaussian head's tanh(mean)) or, for the Gaussian
// head, PolicyNetwork::Sample with eps = standard_normals [batch, act_dim]:
// tanh(mean + exp(clamp(log_std)) eps), so zero normals give Forward's
// actions exactly. batch == 0 is a no-op; batch < 0 and normals for the
// deterministic head are a DTD3_CHECK.
void MlpPolicyForward(const MlpPolicyDims& dims, const float* flat, const float* obs, int batch,
                      const float* standard_normals, MlpScratch* scratch, float* actions_out);

// Sets OpenBLAS's thread pool to n threads if the process's BLAS is
// OpenBLAS (looked up at run time, so it works whichever BLAS LibTorch was
// linked against: Debian picks it through alternatives); otherwise a no-op.
void SetOpenBlasThreads(int n);

}  // namespace dtd3::nn

#endif  // DTD3_COMMON_NN_MLP_FORWARD_H_
