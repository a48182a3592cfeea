#include "app/restart_policy.h"

#include <algorithm>
#include <cmath>

#include "common/util/check.h"

namespace dtd3::app {

util::Status ValidateRestartOptions(const RestartOptions& o) {
  using util::Status;
  auto num = [](double v) {
    std::string s = std::to_string(v);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  };
  if (o.max_restarts < 0) {
    return Status::InvalidArgument("--max-restarts (" + std::to_string(o.max_restarts) + ") must be >= 0");
  }
  if (!(o.window_s > 0) || !std::isfinite(o.window_s)) {
    return Status::InvalidArgument("--restart-window-s (" + num(o.window_s) + ") must be a finite number > 0");
  }
  if (!(o.first_delay_s >= 0) || !std::isfinite(o.first_delay_s)) {
    return Status::InvalidArgument("--restart-delay-s (" + num(o.first_delay_s) + ") must be a finite number >= 0");
  }
  if (!(o.max_delay_s >= o.first_delay_s) || !std::isfinite(o.max_delay_s)) {
    return Status::InvalidArgument("--restart-max-delay-s (" + num(o.max_delay_s) +
                                   ") must be finite and >= --restart-delay-s (" + num(o.first_delay_s) + ")");
  }
  return Status::Ok();
}

RestartPolicy::RestartPolicy(const RestartOptions& options) : options_(options) {
  const util::Status problem = ValidateRestartOptions(options);
  DTD3_CHECK(problem.ok()) << "RestartPolicy: " << problem.message();
}

RestartPolicy::Decision RestartPolicy::OnDeath(Clock::time_point now) {
  const auto window = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.window_s));
  while (!recent_.empty() && now - recent_.front() >= window) recent_.pop_front();
  Decision d;
  d.max_restarts = options_.max_restarts;
  d.attempt = static_cast<int>(recent_.size()) + 1;
  if (d.attempt > options_.max_restarts) return d;  // exhausted
  d.restart = true;
  // Doubling back-off; the exponent is capped before pow so it never overflows.
  const int doublings = std::min(d.attempt - 1, 62);
  d.delay_s = std::min(options_.max_delay_s, options_.first_delay_s * std::ldexp(1.0, doublings));
  recent_.push_back(now);
  ++total_restarts_;
  return d;
}

}  // namespace dtd3::app
