#include "learner/entropy_bonus.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "common/util/check.h"

namespace dtd3::learner {

EntropyBonus::EntropyBonus(int state_dim, int embed_dim, int k, uint64_t seed)
    : state_dim_(state_dim), embed_dim_(embed_dim), k_(k) {
  DTD3_CHECK(state_dim >= 1 && embed_dim >= 1 && k >= 1) << "EntropyBonus: state_dim (" + std::to_string(state_dim) +
                                                                "), embed_dim (" + std::to_string(embed_dim) +
                                                                ") and k (" + std::to_string(k) + ") must be >= 1";
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f / std::sqrt(static_cast<float>(state_dim)));
  w_.resize(static_cast<size_t>(embed_dim) * state_dim);
  for (float& x : w_) x = normal(rng);
}

double EntropyBonus::running_std() const {
  if (count_ < 2) return 1.0;
  const double var = m2_ / (count_ - 1);
  return var > 1e-12 ? std::sqrt(var) : 1.0;
}

void EntropyBonus::Compute(const float* states, int n, bool update_statistics, float* bonus) {
  DTD3_CHECK(n >= 0) << "EntropyBonus::Compute: n (" + std::to_string(n) + ") must be >= 0";
  if (n < k_ + 1) {
    std::fill(bonus, bonus + n, 0.0f);
    last_mean_r_ = 0;
    return;
  }
  const int d = state_dim_, e = embed_dim_;
  if (embedded_.size() < static_cast<size_t>(n) * e) {
    embedded_.resize(static_cast<size_t>(n) * e);
    dist_.resize(n);
    r_.resize(n);
  }
  for (int i = 0; i < n; ++i) {
    const float* s = states + static_cast<size_t>(i) * d;
    float* y = embedded_.data() + static_cast<size_t>(i) * e;
    for (int j = 0; j < e; ++j) {
      const float* w = w_.data() + static_cast<size_t>(j) * d;
      float acc = 0;
      for (int c = 0; c < d; ++c) acc += w[c] * s[c];
      y[j] = acc;
    }
  }
  double sum_r = 0;
  for (int i = 0; i < n; ++i) {
    const float* yi = embedded_.data() + static_cast<size_t>(i) * e;
    int m = 0;
    for (int o = 0; o < n; ++o) {
      if (o == i) continue;
      const float* yo = embedded_.data() + static_cast<size_t>(o) * e;
      float acc = 0;
      for (int j = 0; j < e; ++j) {
        const float diff = yi[j] - yo[j];
        acc += diff * diff;
      }
      dist_[m++] = acc;
    }
    // The k-th smallest of the n - 1 distances to the others.
    std::nth_element(dist_.begin(), dist_.begin() + (k_ - 1), dist_.begin() + m);
    r_[i] = std::log1p(std::sqrt(static_cast<double>(dist_[k_ - 1])));
    sum_r += r_[i];
  }
  last_mean_r_ = sum_r / n;
  if (update_statistics) {
    for (int i = 0; i < n; ++i) {
      count_ += 1;
      const double delta = r_[i] - mean_;
      mean_ += delta / count_;
      m2_ += delta * (r_[i] - mean_);
    }
  }
  const double inv_std = 1.0 / running_std();
  for (int i = 0; i < n; ++i) bonus[i] = static_cast<float>(r_[i] * inv_std);
}

std::vector<double> EntropyBonus::State() const {
  std::vector<double> state = {count_, mean_, m2_};
  state.insert(state.end(), w_.begin(), w_.end());
  return state;
}

util::Status EntropyBonus::SetState(const std::vector<double>& state) {
  const size_t expected = 3 + w_.size();
  if (state.size() != expected || !(state[0] >= 0) || !(state[2] >= 0) ||
      !std::all_of(state.begin(), state.end(), [](double x) { return std::isfinite(x); })) {
    return util::Status::DataLoss("entropy bonus state: expected " + std::to_string(expected) +
                                  " finite values (count >= 0, mean, M2 >= 0, embedding), got " +
                                  std::to_string(state.size()));
  }
  count_ = state[0];
  mean_ = state[1];
  m2_ = state[2];
  for (size_t i = 0; i < w_.size(); ++i) w_[i] = static_cast<float>(state[3 + i]);
  return util::Status::Ok();
}

}  // namespace dtd3::learner
