// Who this process is, for the identity every message and status carries
// (idl/wire.idl, "Process identity"): the host name and the pid. The
// incarnation is the role's own (each role documents how it draws it).
#ifndef DTD3_COMMON_UTIL_PROCESS_IDENTITY_H_
#define DTD3_COMMON_UTIL_PROCESS_IDENTITY_H_

#include <unistd.h>

#include <cstdint>
#include <string>

namespace dtd3::util {

// gethostname(), or "unknown-host" if it fails. Cached after the first call.
inline const std::string& HostName() {
  static const std::string name = [] {
    char buf[256] = {};
    if (gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return std::string("unknown-host");
    return std::string(buf);
  }();
  return name;
}

inline uint32_t ProcessId() { return static_cast<uint32_t>(getpid()); }

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_PROCESS_IDENTITY_H_
