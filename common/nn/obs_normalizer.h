// ObsNormalizer: running per-feature mean and standard deviation of the
// policy's state, and the affine map (x - mean) / std, clipped to
// +-kObsNormClip, that the actor and the critics see instead of raw states.
//
// Why: the 29-value observation mixes features of very different scales.
// Relative obstacle positions are a few hundredths of the arena, while the
// nearest threat's finite-difference acceleration under 2 m storm noise
// reaches tens of u_max (and over a hundred on an outlier). Unnormalised,
// those noisy inputs dominate the first layer.
//
// Ownership of the statistics: the learner updates them from the states of
// the batches it trains on (Update), and they travel inside the policy's
// flat parameter vector (nn::PolicyNetwork's layout: mean, then 1/std, then
// the MLP), so actors, the learner, checkpoints and `dtd3 eval` always apply
// the same map to the same weights.
//
// Statistics are kept in double (Chan et al.'s pairwise combination of
// batch moments), so a long run does not drift. The standard deviation is
// floored at kObsNormMinStd: a constant feature (an empty obstacle slot's
// sentinel) maps to 0 rather than dividing by 0.
// Not thread-safe. Update is O(n * dim); Apply is O(n * dim) and allocates
// nothing.
#ifndef DTD3_COMMON_NN_OBS_NORMALIZER_H_
#define DTD3_COMMON_NN_OBS_NORMALIZER_H_

#include <cstdint>
#include <vector>

#include "common/util/status.h"

namespace dtd3::nn {

// Normalised values are clipped to [-kObsNormClip, kObsNormClip] (an outlier
// report stays a large input without saturating the network).
inline constexpr float kObsNormClip = 5.0f;
inline constexpr double kObsNormMinStd = 1e-2;

class ObsNormalizer {
 public:
  // Identity map (mean 0, std 1) with no samples seen. dim must be >= 1.
  explicit ObsNormalizer(int dim);

  // Folds rows [n, dim] into the running moments and refreshes the map.
  // Non-finite values are not expected here (the replay server rejects them).
  void Update(const float* rows, int n);

  // out[i] = clip((in[i] - mean) * inv_std), rows [n, dim]; in == out is allowed.
  void Apply(const float* in, int n, float* out) const;

  int dim() const { return static_cast<int>(mean_.size()); }
  double count() const { return count_; }
  // The map as float32, in the order of the policy's flat vector.
  const std::vector<float>& mean() const { return mean_f_; }
  const std::vector<float>& inv_std() const { return inv_std_f_; }

  // Checkpointing: the raw moments (count, mean, M2), all as doubles.
  std::vector<double> State() const;
  // DATA_LOSS (nothing changed) if the state's size does not fit dim.
  [[nodiscard]] util::Status SetState(const std::vector<double>& state);

 private:
  void Refresh();

  double count_ = 0.0;
  std::vector<double> mean_, m2_;
  std::vector<float> mean_f_, inv_std_f_;
};

}  // namespace dtd3::nn

#endif  // DTD3_COMMON_NN_OBS_NORMALIZER_H_
