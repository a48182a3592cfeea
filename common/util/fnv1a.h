// FNV-1a 64 over a string: the layout hashes of the networks (PolicyNetwork,
// the set encoder, ATREM) are this over a description of their parameters.
#ifndef DTD3_COMMON_UTIL_FNV1A_H_
#define DTD3_COMMON_UTIL_FNV1A_H_

#include <cstdint>
#include <string>

namespace dtd3::util {

inline uint64_t Fnv1a(const std::string& s) {
  uint64_t hash = 14695981039346656037ULL;
  for (unsigned char c : s) {
    hash ^= c;
    hash *= 1099511628211ULL;
  }
  return hash;
}

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_FNV1A_H_
