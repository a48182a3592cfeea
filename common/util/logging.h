// Process-wide logging for the dtd3 roles: spdlog to the terminal and, when
// a run directory is given, to <run_dir>/logs/<role>-<id>.log as well.
#ifndef DTD3_COMMON_UTIL_LOGGING_H_
#define DTD3_COMMON_UTIL_LOGGING_H_

#include <spdlog/spdlog.h>

#include <string>

namespace dtd3::util {

// Installs the default logger "<role>-<id>". Call once from main of a role.
void SetupLogging(const std::string& role, int id, const std::string& run_dir);

// Logs at most once per `period_s` per key (rate-limited warnings for bad
// input from the network); returns how many were suppressed since the last.
class RateLimitedLog {
 public:
  explicit RateLimitedLog(double period_s = 1.0) : period_s_(period_s) {}
  // True if the caller should log now; *suppressed gets the skipped count.
  bool ShouldLog(uint64_t* suppressed);

 private:
  double period_s_;
  double last_s_ = -1e18;
  uint64_t suppressed_ = 0;
};

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_LOGGING_H_
