// LagrangeMultiplier: the multiplier lambda >= 0 with which a constrained
// agent (learner/dynamic_td3_agent.h) weighs its cost critic against its
// task critic, driven by the episode costs actors measure.
//
// Data path: actor episode report -> LearnerService -> Agent::OnEpisode ->
// AddEpisode(cost) -> one multiplier step -> lambda() in the next actor loss.
//
// J_c is the mean undiscounted cost of the last `window_episodes` finished
// episodes (fewer before that many arrived). Every AddEpisode takes one
// step with D = J_c - cost_limit:
//   DUAL  lambda <- clip(lambda + lr D, 0, lambda_max)
//   PID   (Stooke, Achiam, Abbeel 2020, "Responsive safety in RL by PID
//         Lagrangian methods")
//         I      <- clip(I + ki D, 0, lambda_max)     anti-windup clip
//         P      <- EMA(D)
//         Dterm  =  max(0, EMA(J_c) - [EMA(J_c) d_delay steps earlier])
//         lambda =  clip(kp P + I + kd Dterm, 0, lambda_max)
// EMA(x) <- ema_decay EMA(x) + (1 - ema_decay) x, started at the first
// value (not at 0, which would make the first derivative a spurious kick);
// the delay line starts filled with that first value.
//
// The whole state (lambda, I, both EMAs, the delay line, the episode
// window, counters) round-trips through State/SetState for checkpoints, so
// a resumed run takes exactly the steps the saved one would have.
//
// Torch-free. Not thread-safe (owned by one agent, see agent.h).
// AddEpisode is O(1) (amortised: the window sum is recomputed once per
// window_episodes steps, so rounding cannot drift); nothing allocates after
// construction.
#ifndef DTD3_LEARNER_LAGRANGE_H_
#define DTD3_LEARNER_LAGRANGE_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/util/status.h"

namespace dtd3::config {
class LagrangeConfig;
}  // namespace dtd3::config

namespace dtd3::learner {

class LagrangeMultiplier {
 public:
  // An invalid configuration is a DTD3_CHECK naming the field, its value and
  // the rule (config::ValidateLagrange, which config::Validate runs first).
  explicit LagrangeMultiplier(const config::LagrangeConfig& config);

  // Largest episode cost taken: far above any episode's (steps x the
  // largest step cost), and small enough that window sums and the EMAs stay
  // finite (window_episodes <= 100000), so the state is always saveable.
  static constexpr double kMaxEpisodeCost = 1e12;

  // One finished episode's undiscounted cost, then one multiplier step.
  // A cost that is negative, non-finite or above kMaxEpisodeCost is a
  // DTD3_CHECK (the wire check refuses such episode reports,
  // dds::kMaxEpisodeMagnitude == kMaxEpisodeCost).
  void AddEpisode(double cost);

  double lambda() const { return lambda_; }
  // J_c: the window's mean cost; 0 before the first episode.
  double windowed_cost() const;
  double cost_limit() const { return cost_limit_; }
  double lambda_max() const { return lambda_max_; }
  int64_t episodes() const { return episodes_; }
  // PID terms of the last step (0 in DUAL mode): I, EMA(D), Dterm.
  double integral() const { return integral_; }
  double proportional() const { return ema_delta_; }
  double derivative() const { return derivative_; }

  // Checkpointing: everything above as doubles (a version tag and the
  // window and delay sizes first).
  std::vector<double> State() const;
  // DATA_LOSS (nothing changed) if `state` was not written by State() of a
  // multiplier with the same mode, window_episodes and d_delay (the message
  // names the mismatching field and both values), or holds values outside
  // their bounds.
  [[nodiscard]] util::Status SetState(const std::vector<double>& state);

 private:
  void Step();

  // Configuration (copied, so this header needs no protobuf).
  bool pid_;
  double lr_, lambda_max_, cost_limit_, kp_, ki_, kd_, ema_decay_;
  // State.
  double lambda_ = 0, integral_ = 0, ema_delta_ = 0, ema_cost_ = 0, derivative_ = 0;
  bool ema_started_ = false;
  int64_t episodes_ = 0;
  std::vector<double> window_;  // ring of the last window_episodes costs
  size_t window_count_ = 0, window_pos_ = 0;
  double window_sum_ = 0;
  std::vector<double> delay_;  // ring of the last d_delay EMA(J_c) values
  size_t delay_pos_ = 0;
};

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_LAGRANGE_H_
