// A decimal integer that is the whole of `text` and fits `Int` (no sign
// for unsigned types, no spaces, no trailing characters): the strict read
// of a number from a manifest line. Header-only.
#ifndef DTD3_COMMON_UTIL_PARSE_INT_H_
#define DTD3_COMMON_UTIL_PARSE_INT_H_

#include <charconv>
#include <string_view>
#include <system_error>

namespace dtd3::util {

template <typename Int>
bool ParseWholeInt(std::string_view text, Int* out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *out);
  return ec == std::errc() && ptr == end;
}

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_PARSE_INT_H_
