// DTD3_CHECK(cond) << "context": kills the process when an internal
// invariant is broken (a bug, never bad outside input;
// outside input gets a Status). Active in every build type, unlike assert().
// Tested by death tests. Costs one branch when the condition holds.
#ifndef DTD3_COMMON_UTIL_CHECK_H_
#define DTD3_COMMON_UTIL_CHECK_H_

#include <cstdlib>
#include <iostream>
#include <sstream>

namespace dtd3::util::internal {

class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* condition) {
    stream_ << file << ":" << line << ": check failed: " << condition << " ";
  }
  CheckFailure(const CheckFailure&) = delete;
  CheckFailure& operator=(const CheckFailure&) = delete;
  ~CheckFailure() {  // never returns
    std::cerr << stream_.str() << std::endl;
    std::abort();
  }
  std::ostream& stream() { return stream_; }

 private:
  std::ostringstream stream_;
};

}  // namespace dtd3::util::internal

#define DTD3_CHECK(cond) \
  while (!(cond)) ::dtd3::util::internal::CheckFailure(__FILE__, __LINE__, #cond).stream()

#endif  // DTD3_COMMON_UTIL_CHECK_H_
