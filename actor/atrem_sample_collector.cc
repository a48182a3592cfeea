#include "actor/atrem_sample_collector.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "common/env/vec_env.h"
#include "common/perception/pag_kf.h"
#include "common/util/check.h"

namespace dtd3::actor {
AtremSampleCollector::AtremSampleCollector(const config::Config& config, int num_envs, uint64_t seed, int capacity)
    : input_floats_(perception::AtremShape::FromConfig(config.perception(), config.env()).input_floats()),
      fraction_(config.perception().online().sample_fraction()),
      capacity_(capacity),
      rng_(env::MixSeed(seed, 0xa7e3ull)) {
  DTD3_CHECK(num_envs >= 1 && capacity >= 1) << "AtremSampleCollector: num_envs (" + std::to_string(num_envs) +
                                                    ") and capacity (" + std::to_string(capacity) + ") must be >= 1";
  const auto shape = perception::AtremShape::FromConfig(config.perception(), config.env());
  const auto filter = perception::PagKfParams::FromConfig(config.perception().filter(), config.env());
  labelers_.reserve(num_envs);
  for (int i = 0; i < num_envs; ++i) labelers_.emplace_back(shape, filter);
  scratch_.input_floats = input_floats_;
  inputs_.resize(static_cast<size_t>(capacity) * input_floats_);
  targets_.resize(static_cast<size_t>(capacity) * 2);
  baselines_.resize(static_cast<size_t>(capacity) * 2);
}

void AtremSampleCollector::Observe(const env::VecEnv& envs, const env::StepResult* results) {
  const int k = std::min<int>(envs.size(), static_cast<int>(labelers_.size()));
  for (int i = 0; i < k; ++i) {
    if (results == nullptr || results[i].terminated || results[i].truncated) labelers_[i].Reset();
    scratch_.Clear();
    labelers_[i].Step(envs.env(i).sensor(), envs.env(i).threats(), &scratch_);
    labelled_ += scratch_.size();
    for (int s = 0; s < scratch_.size(); ++s) {
      if (rng_.Uniform() < fraction_) Keep(scratch_, s);
    }
  }
}

void AtremSampleCollector::Keep(const perception::AtremDataset& from, int i) {
  const int slot = (head_ + count_) % capacity_;
  std::memcpy(inputs_.data() + static_cast<size_t>(slot) * input_floats_,
              from.inputs.data() + static_cast<size_t>(i) * input_floats_, sizeof(float) * input_floats_);
  std::memcpy(targets_.data() + 2 * slot, from.target_m.data() + 2 * i, 2 * sizeof(float));
  std::memcpy(baselines_.data() + 2 * slot, from.cv_m.data() + 2 * i, 2 * sizeof(float));
  ++kept_;
  if (count_ < capacity_) {
    ++count_;
  } else {
    head_ = (head_ + 1) % capacity_;  // the oldest was overwritten
    ++dropped_;
  }
}

int AtremSampleCollector::Take(int max_count, std::vector<float>* inputs, std::vector<float>* targets_m,
                               std::vector<float>* baseline_m) {
  const int n = std::max(0, std::min(max_count, count_));
  inputs->resize(static_cast<size_t>(n) * input_floats_);
  targets_m->resize(static_cast<size_t>(n) * 2);
  baseline_m->resize(static_cast<size_t>(n) * 2);
  for (int j = 0; j < n; ++j) {
    const int slot = (head_ + j) % capacity_;
    std::memcpy(inputs->data() + static_cast<size_t>(j) * input_floats_,
                inputs_.data() + static_cast<size_t>(slot) * input_floats_, sizeof(float) * input_floats_);
    std::memcpy(targets_m->data() + 2 * j, targets_.data() + 2 * slot, 2 * sizeof(float));
    std::memcpy(baseline_m->data() + 2 * j, baselines_.data() + 2 * slot, 2 * sizeof(float));
  }
  head_ = (head_ + n) % capacity_;
  count_ -= n;
  return n;
}

}  // namespace dtd3::actor
