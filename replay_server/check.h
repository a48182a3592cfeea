// REPLAY_CHECK(cond) << "context": kills the process when an internal
// invariant of the replay core is broken (a bug, never bad outside input;
// outside input gets a Status). Active in every build type, unlike assert().
// Tested by death tests.
//
// TODO(lead): move to common/util/check.h once that exists.
#ifndef DTD3_REPLAY_SERVER_CHECK_H_
#define DTD3_REPLAY_SERVER_CHECK_H_

#include <cstdlib>
#include <iostream>
#include <sstream>

namespace dtd3::replay::internal {

class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* condition) {
    stream_ << file << ":" << line << ": REPLAY_CHECK failed: " << condition << " ";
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

}  // namespace dtd3::replay::internal

#define REPLAY_CHECK(cond) \
  while (!(cond)) ::dtd3::replay::internal::CheckFailure(__FILE__, __LINE__, #cond).stream()

#endif  // DTD3_REPLAY_SERVER_CHECK_H_
