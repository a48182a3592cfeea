// EntropyBonus: the intrinsic reward of TD3-EE, our reading of the paper's
// "Entropy Explorer" (its source gives no formulas; docs/AGENTS.md): an
// RE3-style state-entropy estimate (Seo et al. 2021) computed within each
// sampled minibatch.
//
//   y_i   = W s_i                       a fixed random embedding, W [e, d]
//                                       drawn once from N(0, 1/d)
//   D_i   = || y_i - y_i^(k) ||_2       distance to the k-th nearest other
//                                       item of the same batch
//   r_i   = log(1 + D_i)                the particle estimate's per-item term
//   b_i   = r_i / std(r)                normalised by the running std of all
//                                       r seen so far (Welford, in doubles)
//
// The agent adds beta_t * b_i to the scaled reward, beta_t = beta_0 (1 -
// rho)^t with t its update count, so exploration pressure fades as training
// goes on. A batch smaller than k + 1 items gives no bonus (all zero).
//
// Torch-free, no allocation per call once sized for the largest batch
// (buffers grow on the first call of a new size). Cost: O(B^2 e) for the
// distances plus O(B d e) for the embedding; at B = 256, e = 32 about 2 M
// multiply-adds. Not thread-safe.
#ifndef DTD3_LEARNER_ENTROPY_BONUS_H_
#define DTD3_LEARNER_ENTROPY_BONUS_H_

#include <cstdint>
#include <vector>

#include "common/util/status.h"

namespace dtd3::learner {

class EntropyBonus {
 public:
  // state_dim, embed_dim and k must be >= 1 (DTD3_CHECK).
  EntropyBonus(int state_dim, int embed_dim, int k, uint64_t seed);

  // states [n, state_dim] -> bonus [n] (b_i above). `update_statistics`
  // folds this batch's r into the running std first (the learner's update
  // does; a diagnostic target computation does not). Until two values have
  // been seen the std is taken as 1. n < 0 is a DTD3_CHECK.
  void Compute(const float* states, int n, bool update_statistics, float* bonus);

  // Mean r (before normalisation) of the last Compute, for the status line.
  double last_mean_log_distance() const { return last_mean_r_; }
  double running_std() const;

  // Everything a checkpoint needs: the running statistics (count, mean, M2)
  // followed by the embedding W (so a resumed agent need not share the seed).
  std::vector<double> State() const;
  // DATA_LOSS (nothing changed) for a state of the wrong size, with a
  // negative count / M2 or non-finite values.
  [[nodiscard]] util::Status SetState(const std::vector<double>& state);

  int state_dim() const { return state_dim_; }
  int embed_dim() const { return embed_dim_; }
  int k() const { return k_; }

 private:
  int state_dim_, embed_dim_, k_;
  std::vector<float> w_;         // [e, d]
  std::vector<float> embedded_;  // [n, e]
  std::vector<float> dist_;      // [n]: squared distances from one item
  std::vector<double> r_;        // [n]
  double count_ = 0, mean_ = 0, m2_ = 0;
  double last_mean_r_ = 0;
};

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_ENTROPY_BONUS_H_
