#include "learner/lagrange.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "common/config/config.h"
#include "common/util/check.h"
#include "idl/config.pb.h"

namespace dtd3::learner {
namespace {

constexpr double kStateVersion = 1;
// version, mode, window size, delay size, lambda, I, EMA(D), EMA(J_c), Dterm,
// EMA started, episodes, window count, window position, delay position,
// window sum (stored, not recomputed: a running sum need not equal a fresh
// one bit for bit, and a resumed run must step exactly like the saved one).
constexpr size_t kHeader = 15;

const config::LagrangeConfig& Validated(const config::LagrangeConfig& c) {
  try {
    config::ValidateLagrange(c, "agent.lagrange");
  } catch (const config::ConfigError& e) {
    DTD3_CHECK(false) << e.what();
  }
  return c;
}

util::Status BadState(const std::string& field, double saved, double expected) {
  return util::Status::DataLoss("Lagrange state: " + field + " (" + std::to_string(saved) + ") does not match (" +
                                std::to_string(expected) + ")");
}

}  // namespace

LagrangeMultiplier::LagrangeMultiplier(const config::LagrangeConfig& config)
    : pid_(Validated(config).mode() == config::LagrangeConfig::PID),
      lr_(config.lr()),
      lambda_max_(config.lambda_max()),
      cost_limit_(config.cost_limit()),
      kp_(config.kp()),
      ki_(config.ki()),
      kd_(config.kd()),
      ema_decay_(config.ema_decay()),
      window_(static_cast<size_t>(config.window_episodes()), 0.0),
      delay_(static_cast<size_t>(config.d_delay()), 0.0) {
  // PID: the integral carries the starting value, so lambda starts there too.
  lambda_ = config.lambda_init();
  if (pid_) integral_ = config.lambda_init();
}

double LagrangeMultiplier::windowed_cost() const {
  return window_count_ == 0 ? 0.0 : window_sum_ / static_cast<double>(window_count_);
}

void LagrangeMultiplier::AddEpisode(double cost) {
  DTD3_CHECK(std::isfinite(cost) && cost >= 0 && cost <= kMaxEpisodeCost)
      << "Lagrange: episode cost (" + std::to_string(cost) + ") must be finite and in [0, " +
             std::to_string(kMaxEpisodeCost) + "]";
  window_sum_ += cost - window_[window_pos_];
  window_[window_pos_] = cost;
  window_pos_ = (window_pos_ + 1) % window_.size();
  window_count_ = std::min(window_count_ + 1, window_.size());
  if (window_pos_ == 0) window_sum_ = std::accumulate(window_.begin(), window_.end(), 0.0);  // no drift
  ++episodes_;
  Step();
}

void LagrangeMultiplier::Step() {
  const double jc = windowed_cost();
  const double delta = jc - cost_limit_;
  if (!pid_) {
    lambda_ = std::clamp(lambda_ + lr_ * delta, 0.0, lambda_max_);
    return;
  }
  if (!ema_started_) {
    ema_delta_ = delta;
    ema_cost_ = jc;
    std::fill(delay_.begin(), delay_.end(), jc);
    ema_started_ = true;
  } else {
    ema_delta_ = ema_decay_ * ema_delta_ + (1 - ema_decay_) * delta;
    ema_cost_ = ema_decay_ * ema_cost_ + (1 - ema_decay_) * jc;
  }
  integral_ = std::clamp(integral_ + ki_ * delta, 0.0, lambda_max_);
  derivative_ = std::max(0.0, ema_cost_ - delay_[delay_pos_]);
  delay_[delay_pos_] = ema_cost_;
  delay_pos_ = (delay_pos_ + 1) % delay_.size();
  lambda_ = std::clamp(kp_ * ema_delta_ + integral_ + kd_ * derivative_, 0.0, lambda_max_);
}

std::vector<double> LagrangeMultiplier::State() const {
  std::vector<double> s = {kStateVersion,
                           pid_ ? 1.0 : 0.0,
                           static_cast<double>(window_.size()),
                           static_cast<double>(delay_.size()),
                           lambda_,
                           integral_,
                           ema_delta_,
                           ema_cost_,
                           derivative_,
                           ema_started_ ? 1.0 : 0.0,
                           static_cast<double>(episodes_),
                           static_cast<double>(window_count_),
                           static_cast<double>(window_pos_),
                           static_cast<double>(delay_pos_),
                           window_sum_};
  s.insert(s.end(), window_.begin(), window_.end());
  s.insert(s.end(), delay_.begin(), delay_.end());
  return s;
}

util::Status LagrangeMultiplier::SetState(const std::vector<double>& s) {
  if (s.size() < kHeader) return BadState("size", static_cast<double>(s.size()), static_cast<double>(kHeader));
  if (s[0] != kStateVersion) return BadState("version", s[0], kStateVersion);
  if (s[1] != (pid_ ? 1.0 : 0.0)) return BadState("mode (1 = PID)", s[1], pid_ ? 1.0 : 0.0);
  if (s[2] != static_cast<double>(window_.size())) return BadState("window_episodes", s[2], window_.size());
  if (s[3] != static_cast<double>(delay_.size())) return BadState("d_delay", s[3], delay_.size());
  const size_t expected = kHeader + window_.size() + delay_.size();
  if (s.size() != expected) return BadState("size", static_cast<double>(s.size()), static_cast<double>(expected));
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!in(s[4], 0, lambda_max_)) return BadState("lambda (must be in [0, lambda_max])", s[4], lambda_max_);
  if (!in(s[5], 0, lambda_max_)) return BadState("integral (must be in [0, lambda_max])", s[5], lambda_max_);
  if (!in(s[11], 0, window_.size()) || !in(s[12], 0, window_.size() - 1) || !in(s[13], 0, delay_.size() - 1)) {
    return util::Status::DataLoss("Lagrange state: window/delay positions out of range");
  }
  for (size_t i = 4; i < expected; ++i) {
    if (!std::isfinite(s[i])) return util::Status::DataLoss("Lagrange state: non-finite value at " + std::to_string(i));
  }
  lambda_ = s[4];
  integral_ = s[5];
  ema_delta_ = s[6];
  ema_cost_ = s[7];
  derivative_ = s[8];
  ema_started_ = s[9] != 0;
  episodes_ = static_cast<int64_t>(s[10]);
  window_count_ = static_cast<size_t>(s[11]);
  window_pos_ = static_cast<size_t>(s[12]);
  delay_pos_ = static_cast<size_t>(s[13]);
  std::copy(s.begin() + kHeader, s.begin() + kHeader + window_.size(), window_.begin());
  std::copy(s.begin() + kHeader + window_.size(), s.end(), delay_.begin());
  window_sum_ = s[14];
  return util::Status::Ok();
}

}  // namespace dtd3::learner
