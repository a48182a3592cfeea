// PhaseClock: where a role's loop spends its wall time. The loop names its
// phases once (e.g. the learner's "update", "wait", "publish",
// "checkpoint"), times each stretch of work into one of them (a Scope, or
// Add), and at every status report takes the fractions of the report's
// window per phase; what no phase claimed is "other". The fractions go into
// the status JSON as flat fields "time_<phase>" (which `dtd3 plot` draws,
// common/plot/run_plots.cc) and into the log line as percentages.
//
// Thread-compatible: one clock per thread (a role with several busy
// threads, like the replay server, has one per thread).
#ifndef DTD3_COMMON_UTIL_PHASE_CLOCK_H_
#define DTD3_COMMON_UTIL_PHASE_CLOCK_H_

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace dtd3::util {

class PhaseClock {
 public:
  using Clock = std::chrono::steady_clock;

  // Phase i is names[i]; names are JSON-safe identifiers.
  explicit PhaseClock(std::vector<std::string> names) : names_(std::move(names)), seconds_(names_.size(), 0.0) {}

  size_t size() const { return names_.size(); }
  const std::string& name(size_t phase) const { return names_[phase]; }

  // Adds `seconds` (clamped at 0) to `phase` (< size()).
  void Add(size_t phase, double seconds) { seconds_[phase] += std::max(0.0, seconds); }

  // Times its own lifetime into one phase.
  class Scope {
   public:
    Scope(PhaseClock* clock, size_t phase) : clock_(clock), phase_(phase), start_(Clock::now()) {}
    ~Scope() { clock_->Add(phase_, std::chrono::duration<double>(Clock::now() - start_).count()); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    PhaseClock* clock_;
    size_t phase_;
    Clock::time_point start_;
  };
  Scope Time(size_t phase) { return Scope(this, phase); }

  // The fractions of a window of `window_s` seconds (> 0; else all 0) per
  // phase since the last call, then starts the next window. A phase's
  // fraction is at most 1; other() is what is left (>= 0).
  struct Fractions {
    std::vector<double> phase;
    double other = 0;
  };
  Fractions Take(double window_s) {
    Fractions f;
    f.phase.assign(seconds_.size(), 0.0);
    double claimed = 0;
    for (size_t i = 0; i < seconds_.size(); ++i) {
      f.phase[i] = window_s > 0 ? std::min(1.0, seconds_[i] / window_s) : 0.0;
      claimed += f.phase[i];
      seconds_[i] = 0;
    }
    f.other = window_s > 0 ? std::max(0.0, 1.0 - claimed) : 0.0;
    return f;
  }

  // ,"time_<phase>":0.123,...,"time_other":0.010 (leading comma, to append
  // inside a JSON object).
  std::string Json(const Fractions& f) const {
    std::string out;
    char buf[96];
    for (size_t i = 0; i < names_.size(); ++i) {
      std::snprintf(buf, sizeof buf, ",\"time_%s\":%.3f", names_[i].c_str(), f.phase[i]);
      out += buf;
    }
    std::snprintf(buf, sizeof buf, ",\"time_other\":%.3f", f.other);
    return out + buf;
  }

  // "update 61% wait 30% publish 1% checkpoint 0% other 8%".
  std::string Summary(const Fractions& f) const {
    std::string out;
    char buf[96];
    for (size_t i = 0; i < names_.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%s%s %.0f%%", out.empty() ? "" : " ", names_[i].c_str(), 100 * f.phase[i]);
      out += buf;
    }
    std::snprintf(buf, sizeof buf, " other %.0f%%", 100 * f.other);
    return out + buf;
  }

 private:
  std::vector<std::string> names_;
  std::vector<double> seconds_;
};

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_PHASE_CLOCK_H_
