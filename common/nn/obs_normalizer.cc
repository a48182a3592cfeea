#include "common/nn/obs_normalizer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/util/check.h"

namespace dtd3::nn {

ObsNormalizer::ObsNormalizer(int dim) {
  DTD3_CHECK(dim >= 1) << "ObsNormalizer dim (" + std::to_string(dim) + ") must be >= 1";
  mean_.assign(dim, 0.0);
  m2_.assign(dim, 0.0);
  mean_f_.assign(dim, 0.0f);
  inv_std_f_.assign(dim, 1.0f);
}

void ObsNormalizer::Update(const float* rows, int n) {
  if (n <= 0) return;
  const int d = dim();
  const double nb = n;
  const double total = count_ + nb;
  for (int j = 0; j < d; ++j) {
    double batch_mean = 0.0;
    for (int i = 0; i < n; ++i) batch_mean += rows[static_cast<size_t>(i) * d + j];
    batch_mean /= nb;
    double batch_m2 = 0.0;
    for (int i = 0; i < n; ++i) {
      const double e = rows[static_cast<size_t>(i) * d + j] - batch_mean;
      batch_m2 += e * e;
    }
    const double delta = batch_mean - mean_[j];
    mean_[j] += delta * nb / total;
    m2_[j] += batch_m2 + delta * delta * count_ * nb / total;
  }
  count_ = total;
  Refresh();
}

void ObsNormalizer::Refresh() {
  for (int j = 0; j < dim(); ++j) {
    const double var = count_ > 1.0 ? m2_[j] / count_ : 1.0;
    mean_f_[j] = static_cast<float>(mean_[j]);
    inv_std_f_[j] = static_cast<float>(1.0 / std::max(std::sqrt(var), kObsNormMinStd));
  }
}

void ObsNormalizer::Apply(const float* in, int n, float* out) const {
  const int d = dim();
  for (int i = 0; i < n; ++i) {
    const float* x = in + static_cast<size_t>(i) * d;
    float* y = out + static_cast<size_t>(i) * d;
    for (int j = 0; j < d; ++j) y[j] = std::clamp((x[j] - mean_f_[j]) * inv_std_f_[j], -kObsNormClip, kObsNormClip);
  }
}

std::vector<double> ObsNormalizer::State() const {
  std::vector<double> s;
  s.reserve(1 + 2 * mean_.size());
  s.push_back(count_);
  s.insert(s.end(), mean_.begin(), mean_.end());
  s.insert(s.end(), m2_.begin(), m2_.end());
  return s;
}

util::Status ObsNormalizer::SetState(const std::vector<double>& state) {
  const size_t d = mean_.size();
  if (state.size() != 1 + 2 * d) {
    return util::Status::DataLoss("observation statistics have " + std::to_string(state.size()) +
                                  " values, expected " + std::to_string(1 + 2 * d));
  }
  count_ = state[0];
  std::copy(state.begin() + 1, state.begin() + 1 + d, mean_.begin());
  std::copy(state.begin() + 1 + d, state.end(), m2_.begin());
  Refresh();
  return util::Status::Ok();
}

}  // namespace dtd3::nn
