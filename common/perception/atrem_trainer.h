// AtremTrainer: supervised training of an AtremPredictor on hindsight
// labels (atrem_data.h), torch-free interface (implemented in atrem.cc).
//
// Loss of a batch, the mean over its samples of the Gaussian negative
// log-likelihood of the true displacement y under N(mu, sigma^2 I2), in the
// network's normalised units (y / S_d, S_d = kAtremDisplacementScaleM),
// without the constant log(2 pi):
//   L = mean_i [ s_i + |y_i - mu_i|^2 / (2 exp(s_i)) ],   s = log sigma^2.
// One Step = forward, backward, gradient clipping to a global norm of
// kClipNorm, one torch::optim::Adam step (PyTorch's betas and eps).
//
// The trainer updates the predictor it was given in place; the predictor
// must outlive it, and nobody may call the predictor's Forward while a Step
// runs. Not thread-safe. Step allocates (autograd); it is not a hot path of
// the actor.
#ifndef DTD3_COMMON_PERCEPTION_ATREM_TRAINER_H_
#define DTD3_COMMON_PERCEPTION_ATREM_TRAINER_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "common/perception/atrem.h"
#include "common/perception/atrem_data.h"

namespace dtd3::perception {

class AtremTrainer {
 public:
  static constexpr double kClipNorm = 1.0;

  // learning_rate must be > 0 and `predictor` non-null (DTD3_CHECKs).
  AtremTrainer(AtremPredictor* predictor, double learning_rate, uint64_t seed = 1);
  ~AtremTrainer();
  AtremTrainer(const AtremTrainer&) = delete;
  AtremTrainer& operator=(const AtremTrainer&) = delete;

  // One step on n >= 1 samples: inputs [n, T x 6], targets_m [n, 2] (true
  // displacement from the anchor, metres). Returns the loss L above before
  // the step. n < 1 or a null pointer is a DTD3_CHECK.
  double Step(const float* inputs, const float* targets_m, int n);

  // One step on `batch` samples drawn uniformly with replacement from
  // `data` (the trainer's own generator, seeded by `seed`).
  double StepOnSample(const AtremDataset& data, int batch);

  int64_t steps() const { return steps_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int64_t steps_ = 0;
};

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_ATREM_TRAINER_H_
