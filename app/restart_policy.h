// RestartPolicy: whether, and after what back-off, `dtd3 launch` starts a
// role process again that died without being asked to stop.
//
// One policy per role process (actor-3, learner, replay). The k-th restart
// within the last `window_s` waits first_delay_s * 2^(k-1), capped at
// max_delay_s (0.5, 1, 2, 4, 8, 8, ... s by default). More than
// `max_restarts` deaths within the window exhaust the policy: the process
// stays down and launch reports the run as failed. Restarts older than the
// window are forgotten, so a process that dies rarely is restarted forever
// with the first delay.
//
// Transport-free, no clock of its own (the caller passes `now`), not
// thread-safe. O(max_restarts) per call.
#ifndef DTD3_APP_RESTART_POLICY_H_
#define DTD3_APP_RESTART_POLICY_H_

#include <chrono>
#include <deque>
#include <string>

#include "common/util/status.h"

namespace dtd3::app {

// The defaults of `dtd3 launch --max-restarts, --restart-window-s,
// --restart-delay-s, --restart-max-delay-s` (their one home).
struct RestartOptions {
  int max_restarts = 5;        // per process within window_s; 0: never restart
  double window_s = 60.0;      // restarts older than this are forgotten
  double first_delay_s = 0.5;  // back-off of the first restart in a window
  double max_delay_s = 8.0;    // cap of the doubling back-off
};

// Ok if usable, else kInvalidArgument with the first problem, naming the
// option and its value ("--max-restarts (-1) must be >= 0").
util::Status ValidateRestartOptions(const RestartOptions& options);

class RestartPolicy {
 public:
  using Clock = std::chrono::steady_clock;

  struct Decision {
    bool restart = false;  // false: exhausted, leave the process down
    int attempt = 0;       // 1-based number of this restart within the window
    int max_restarts = 0;  // the window's allowance, for log lines ("2/5")
    double delay_s = 0.0;  // start the process again this long after `now`
  };

  // `options` must pass ValidateRestartOptions (check failure otherwise).
  explicit RestartPolicy(const RestartOptions& options);

  // The process died at `now` (non-decreasing across calls). A granted
  // restart is recorded at once, so the next death counts it.
  Decision OnDeath(Clock::time_point now);

  int total_restarts() const { return total_restarts_; }  // granted, over the whole run
  const RestartOptions& options() const { return options_; }

 private:
  const RestartOptions options_;
  std::deque<Clock::time_point> recent_;  // granted restarts within the window, oldest first
  int total_restarts_ = 0;
};

}  // namespace dtd3::app

#endif  // DTD3_APP_RESTART_POLICY_H_
