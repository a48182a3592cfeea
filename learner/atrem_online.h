// AtremOnline: the learner's half of online ATREM training
// (docs/PERCEPTION.md, "Online training"). Transport-free and torch-free in
// its interface (LibTorch stays in atrem.cc).
//
// Data path:
//   wire::AtremSamples from actors -> Add: checked (shape, finite values),
//   first predicted by the current network for progressive validation
//   (its error on samples it has never trained on, beside constant-velocity
//   extrapolation's) -> a ring buffer of perception.online.buffer_samples
//   (the newest stay)
//   -> AfterPolicyUpdate(updates): once the buffer holds min_samples, one
//   AtremTrainer step (Gaussian NLL, perception.predictor.batch_size
//   samples drawn uniformly from the buffer, learning_rate) after every
//   train_every_updates policy updates
//   -> network() is what the learner publishes as the bundle's "atrem" part
//   and saves in its checkpoint.
// The network starts from `init_dir` (a checkpoint's or atrem_init's model
// directory) if given, else from perception.predictor.seed. The optimiser
// state is not checkpointed: after a restart Adam's moments start afresh.
// Not thread-safe (the learner's loop calls everything from one thread).
#ifndef DTD3_LEARNER_ATREM_ONLINE_H_
#define DTD3_LEARNER_ATREM_ONLINE_H_

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/env/rng.h"
#include "common/perception/atrem.h"
#include "common/perception/atrem_trainer.h"
#include "common/util/status.h"
#include "idl/config.pb.h"

namespace dtd3::learner {

// Progressive validation over the samples added since the last
// TakeValidation: RMS position error (m, Euclidean) of ATREM's and of constant velocity's
// displacement at the horizon.
struct AtremValidation {
  int64_t samples = 0;
  double atrem_rmse_m = 0;
  double cv_rmse_m = 0;
};

// How far ATREM's predictions move as it trains, on a fixed probe: the
// first kProbeSamples samples this learner received (docs/PERCEPTION.md,
// "Stale fused states in replay"). RMS distance (m) between the predicted
// displacements now and at the previous ProbeDrift call, and now and at
// the first call; NaN until the probe is full (the first call only
// records).
struct AtremDrift {
  double since_last_m = std::nan("");
  double since_first_m = std::nan("");
};

class AtremOnline {
 public:
  // `config` must have passed config::Validate, with perception.atrem on.
  // The network starts from perception.predictor.seed's weights.
  explicit AtremOnline(const config::Config& config);
  ~AtremOnline();

  // Replaces the network's weights with a saved model's (before training;
  // the trainer's moments start at zero either way). The errors of
  // perception::LoadAtremModel; the network is unchanged then.
  [[nodiscard]] util::Status LoadModel(const std::string& dir);

  // n samples in the wire layout (AtremSamples). INVALID_ARGUMENT saying
  // why they were refused (nothing is added then).
  [[nodiscard]] util::Status Add(const float* inputs, const float* targets_m, const float* baseline_m, int n,
                                 int input_floats);
  // Call after every policy update; returns whether an ATREM step ran.
  bool AfterPolicyUpdate(int64_t updates);

  perception::AtremPredictor& network() { return *network_; }
  const perception::AtremPredictor& network() const { return *network_; }
  // Training steps, counting those of the run it resumed (ResumeSteps).
  int64_t steps() const { return resumed_steps_ + trainer_->steps(); }
  // The network came from a checkpoint after `steps` steps of training.
  void ResumeSteps(int64_t steps) { resumed_steps_ = steps; }
  int64_t samples_added() const { return added_; }
  int buffered() const { return count_; }
  double last_loss() const { return last_loss_; }
  // Seconds spent in Add's validation forwards and in training steps.
  double validate_seconds() const { return validate_s_; }
  double train_seconds() const { return train_s_; }
  AtremValidation TakeValidation();
  // One forward over the probe (kProbeSamples rows); counts as validation time.
  AtremDrift ProbeDrift();
  static constexpr int kProbeSamples = 256;

 private:
  const int input_floats_;
  const int capacity_;
  const int min_samples_;
  const int every_;
  const int batch_;
  std::unique_ptr<perception::AtremPredictor> network_;
  std::unique_ptr<perception::AtremTrainer> trainer_;
  int64_t resumed_steps_ = 0;
  std::vector<float> inputs_, targets_;       // ring: [capacity, input_floats], [capacity, 2]
  std::vector<float> batch_in_, batch_out_;   // one training batch
  std::vector<float> disp_, sigma_, conf_;    // validation forward outputs
  int head_ = 0, count_ = 0;
  env::Rng rng_;  // draws the training batches
  int64_t added_ = 0;
  double last_loss_ = 0;
  double validate_s_ = 0, train_s_ = 0;
  double sq_atrem_ = 0, sq_cv_ = 0;
  int64_t validated_ = 0;
  std::vector<float> probe_in_;                            // [kProbeSamples, input_floats], filled once
  std::vector<float> probe_first_, probe_last_, probe_now_;  // [kProbeSamples, 2] displacements
};

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_ATREM_ONLINE_H_
