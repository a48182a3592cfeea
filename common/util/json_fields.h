// Reading numbers out of the flat JSON objects the roles publish in their
// status (no JSON library needed for that).
#ifndef DTD3_COMMON_UTIL_JSON_FIELDS_H_
#define DTD3_COMMON_UTIL_JSON_FIELDS_H_

#include <cstdlib>
#include <string>

namespace dtd3::util {

// The number after the first "key": in `json`, or `fallback` if absent.
inline double JsonNumber(const std::string& json, const std::string& key, double fallback = 0) {
  const std::string needle = "\"" + key + "\":";
  const auto at = json.find(needle);
  if (at == std::string::npos) return fallback;
  return std::strtod(json.c_str() + at + needle.size(), nullptr);
}

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_JSON_FIELDS_H_
