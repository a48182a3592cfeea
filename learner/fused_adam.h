// FusedAdam: Adam over a fixed list of float32 buffers, one pass per buffer.
//
// Same update as torch.optim.Adam / torch::optim::Adam with their defaults
// (no weight decay, no AMSGrad):
//   m <- b1 m + (1 - b1) g ;  v <- b2 v + (1 - b2) g^2 ;  t <- t + 1
//   p <- p - lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
// torch's version runs ~8 tensor ops (and 2 temporaries) per parameter
// tensor; on CPU that was ~30% of a TD3 update at batch 64, so the learner
// uses this single loop instead (fused_adam_test.cc checks it against
// torch::optim::Adam). Torch-free: callers pass raw pointers.
//
// Not thread-safe. Step costs O(total size) with no allocation.
#ifndef DTD3_LEARNER_FUSED_ADAM_H_
#define DTD3_LEARNER_FUSED_ADAM_H_

#include <cstddef>
#include <cstdint>
#include <vector>

namespace dtd3::learner {

class FusedAdam {
 public:
  // PyTorch's defaults; our hyperparameters (lr) come from AgentConfig.
  static constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kEps = 1e-8;

  // sizes[i] = number of floats in buffer i. Moments start at zero.
  FusedAdam(double lr, std::vector<size_t> sizes);

  // One step: params[i] and grads[i] each point to sizes[i] floats
  // (CHECKs the list lengths).
  void Step(const std::vector<float*>& params, const std::vector<const float*>& grads);

  double lr() const { return lr_; }
  int64_t steps() const { return steps_; }
  // Moments of all buffers, concatenated in buffer order (for checkpoints).
  std::vector<float>& exp_avg() { return exp_avg_; }
  std::vector<float>& exp_avg_sq() { return exp_avg_sq_; }
  const std::vector<float>& exp_avg() const { return exp_avg_; }
  const std::vector<float>& exp_avg_sq() const { return exp_avg_sq_; }
  void set_steps(int64_t steps) { steps_ = steps; }

 private:
  double lr_;
  std::vector<size_t> sizes_;
  int64_t steps_ = 0;
  std::vector<float> exp_avg_, exp_avg_sq_;
};

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_FUSED_ADAM_H_
