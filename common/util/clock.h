// Wall-clock time for messages that cross processes (latency of weights,
// status time stamps). Steady clocks are used for every local duration.
#ifndef DTD3_COMMON_UTIL_CLOCK_H_
#define DTD3_COMMON_UTIL_CLOCK_H_

#include <chrono>
#include <cstdint>

namespace dtd3::util {

inline uint64_t WallNanos() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_CLOCK_H_
