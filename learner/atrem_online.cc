#include "learner/atrem_online.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "common/env/vec_env.h"
#include "common/perception/atrem_model.h"

namespace dtd3::learner {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

}  // namespace

AtremOnline::AtremOnline(const config::Config& config)
    : input_floats_(perception::AtremShape::FromConfig(config.perception(), config.env()).input_floats()),
      capacity_(config.perception().online().buffer_samples()),
      min_samples_(config.perception().online().min_samples()),
      every_(config.perception().online().train_every_updates()),
      batch_(config.perception().predictor().batch_size()),
      network_(std::make_unique<perception::AtremPredictor>(
          perception::AtremShape::FromConfig(config.perception(), config.env()),
          config.perception().predictor().seed())),
      rng_(env::MixSeed(config.perception().predictor().seed(), 0x0a11e5ull)) {
  trainer_ = std::make_unique<perception::AtremTrainer>(network_.get(), config.perception().predictor().learning_rate(),
                                                        config.perception().predictor().seed());
  inputs_.resize(static_cast<size_t>(capacity_) * input_floats_);
  targets_.resize(static_cast<size_t>(capacity_) * 2);
  batch_in_.resize(static_cast<size_t>(batch_) * input_floats_);
  batch_out_.resize(static_cast<size_t>(batch_) * 2);
}

AtremOnline::~AtremOnline() = default;

util::Status AtremOnline::LoadModel(const std::string& dir) { return perception::LoadAtremModel(dir, network_.get()); }

util::Status AtremOnline::Add(const float* inputs, const float* targets_m, const float* baseline_m, int n,
                              int input_floats) {
  if (input_floats != input_floats_) {
    return util::Status::InvalidArgument("input_floats " + std::to_string(input_floats) +
                                         " != " + std::to_string(input_floats_));
  }
  if (n < 1) return util::Status::InvalidArgument("count " + std::to_string(n));
  const size_t in = static_cast<size_t>(n) * input_floats_;
  for (size_t i = 0; i < in; ++i) {
    if (!std::isfinite(inputs[i]))
      return util::Status::InvalidArgument("inputs[" + std::to_string(i) + "] is not finite");
  }
  for (int i = 0; i < 2 * n; ++i) {
    if (!std::isfinite(targets_m[i]) || !std::isfinite(baseline_m[i])) {
      return util::Status::InvalidArgument("targets_m/baseline_m[" + std::to_string(i) + "] is not finite");
    }
  }
  // Progressive validation: the network has never trained on these.
  const auto t0 = Clock::now();
  disp_.resize(2 * static_cast<size_t>(n));
  sigma_.resize(n);
  conf_.resize(n);
  network_->Forward(inputs, n, {disp_.data(), sigma_.data(), conf_.data()});
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < 2; ++a) {
      const double e = disp_[2 * i + a] - targets_m[2 * i + a];
      const double c = baseline_m[2 * i + a] - targets_m[2 * i + a];
      sq_atrem_ += e * e;
      sq_cv_ += c * c;
    }
  }
  validated_ += n;
  validate_s_ += Seconds(t0);
  for (int i = 0; i < n; ++i) {
    const int slot = (head_ + count_) % capacity_;
    std::memcpy(inputs_.data() + static_cast<size_t>(slot) * input_floats_,
                inputs + static_cast<size_t>(i) * input_floats_, sizeof(float) * input_floats_);
    std::memcpy(targets_.data() + 2 * slot, targets_m + 2 * i, 2 * sizeof(float));
    if (count_ < capacity_) {
      ++count_;
    } else {
      head_ = (head_ + 1) % capacity_;
    }
  }
  const size_t probe_rows = probe_in_.size() / input_floats_;
  if (probe_rows < kProbeSamples) {
    const size_t take = std::min<size_t>(kProbeSamples - probe_rows, n);
    probe_in_.insert(probe_in_.end(), inputs, inputs + take * input_floats_);
  }
  added_ += n;
  return util::Status::Ok();
}

AtremDrift AtremOnline::ProbeDrift() {
  AtremDrift d;
  if (probe_in_.size() < static_cast<size_t>(kProbeSamples) * input_floats_) return d;
  const auto t0 = Clock::now();
  probe_now_.resize(2 * kProbeSamples);
  sigma_.resize(kProbeSamples);
  conf_.resize(kProbeSamples);
  network_->Forward(probe_in_.data(), kProbeSamples, {probe_now_.data(), sigma_.data(), conf_.data()});
  auto rms = [&](const std::vector<float>& then) {
    double sq = 0;
    for (int i = 0; i < kProbeSamples; ++i) {
      const double dx = probe_now_[2 * i] - then[2 * i], dy = probe_now_[2 * i + 1] - then[2 * i + 1];
      sq += dx * dx + dy * dy;
    }
    return std::sqrt(sq / kProbeSamples);
  };
  if (probe_first_.empty()) {
    probe_first_ = probe_last_ = probe_now_;
  } else {
    d.since_last_m = rms(probe_last_);
    d.since_first_m = rms(probe_first_);
    probe_last_.swap(probe_now_);
  }
  validate_s_ += Seconds(t0);
  return d;
}

bool AtremOnline::AfterPolicyUpdate(int64_t updates) {
  if (count_ < min_samples_ || updates % every_ != 0) return false;
  const auto t0 = Clock::now();
  for (int b = 0; b < batch_; ++b) {
    const int slot = (head_ + static_cast<int>(rng_.NextU64() % static_cast<uint64_t>(count_))) % capacity_;
    std::memcpy(batch_in_.data() + static_cast<size_t>(b) * input_floats_,
                inputs_.data() + static_cast<size_t>(slot) * input_floats_, sizeof(float) * input_floats_);
    std::memcpy(batch_out_.data() + 2 * b, targets_.data() + 2 * slot, 2 * sizeof(float));
  }
  last_loss_ = trainer_->Step(batch_in_.data(), batch_out_.data(), batch_);
  train_s_ += Seconds(t0);
  return true;
}

AtremValidation AtremOnline::TakeValidation() {
  AtremValidation v;
  v.samples = validated_;
  if (validated_ > 0) {
    v.atrem_rmse_m = std::sqrt(sq_atrem_ / static_cast<double>(validated_));
    v.cv_rmse_m = std::sqrt(sq_cv_ / static_cast<double>(validated_));
  }
  sq_atrem_ = sq_cv_ = 0;
  validated_ = 0;
  return v;
}

}  // namespace dtd3::learner
