// Whether LibTorch is mapped into this process: what the lean actor
// (app/actor_main.cc) refuses to run with, and what its libraries' tests
// assert is absent.
#ifndef DTD3_COMMON_UTIL_LOADED_LIBRARIES_H_
#define DTD3_COMMON_UTIL_LOADED_LIBRARIES_H_

#include <fstream>
#include <initializer_list>
#include <string>

namespace dtd3::util {

// The path of the first mapping of /proc/self/maps whose path holds one of
// `names` (e.g. "libtorch"), or "" if none does (or the file is unreadable).
inline std::string FirstMappedLibrary(std::initializer_list<const char*> names) {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const size_t path = line.find('/');
    if (path == std::string::npos) continue;
    for (const char* name : names) {
      if (line.find(name, path) != std::string::npos) return line.substr(path);
    }
  }
  return "";
}

// LibTorch's libraries (libtorch*, libc10*), the first one mapped, or "".
inline std::string MappedLibTorch() { return FirstMappedLibrary({"libtorch", "libc10"}); }

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_LOADED_LIBRARIES_H_
