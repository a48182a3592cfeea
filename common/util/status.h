// The project's result type for expected failures (docs/ARCHITECTURE.md,
// "Errors"): the result of every call whose input comes from outside the
// process (actors, the learner, the network, a file) or that may block
// (rate limiter waits). Header-only, so the smallest targets (fuzzers) can
// use it.
//
// Broken internal invariants are not statuses; they are DTD3_CHECKs
// (common/util/check.h). A Status is a plain value: copyable, no allocation when ok.
#ifndef DTD3_COMMON_UTIL_STATUS_H_
#define DTD3_COMMON_UTIL_STATUS_H_

#include <ostream>
#include <string>
#include <utility>

namespace dtd3::util {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,     // bad outside input; message names the field and value
  kDeadlineExceeded,    // a blocking call timed out
  kCancelled,           // the table / rate limiter was closed
  kNotFound,            // a file (a snapshot) does not exist
  kFailedPrecondition,  // a snapshot of another table (layout, size, sampler)
  kDataLoss,            // a corrupt or truncated file
  kInternal,            // an I/O call failed; message has the errno text
  kResourceExhausted,   // the host could not give the memory asked for
};

class Status {
 public:
  Status() = default;  // ok
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return {}; }
  static Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
  static Status DeadlineExceeded(std::string m) { return {StatusCode::kDeadlineExceeded, std::move(m)}; }
  static Status Cancelled(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }
  static Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
  static Status FailedPrecondition(std::string m) { return {StatusCode::kFailedPrecondition, std::move(m)}; }
  static Status DataLoss(std::string m) { return {StatusCode::kDataLoss, std::move(m)}; }
  static Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }
  static Status ResourceExhausted(std::string m) { return {StatusCode::kResourceExhausted, std::move(m)}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "INVALID_ARGUMENT: td_errors[3] (nan) must be finite", or "OK".
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline const char* StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "OK";
    case StatusCode::kInvalidArgument:
      return "INVALID_ARGUMENT";
    case StatusCode::kDeadlineExceeded:
      return "DEADLINE_EXCEEDED";
    case StatusCode::kCancelled:
      return "CANCELLED";
    case StatusCode::kNotFound:
      return "NOT_FOUND";
    case StatusCode::kFailedPrecondition:
      return "FAILED_PRECONDITION";
    case StatusCode::kDataLoss:
      return "DATA_LOSS";
    case StatusCode::kInternal:
      return "INTERNAL";
    case StatusCode::kResourceExhausted:
      return "RESOURCE_EXHAUSTED";
  }
  return "UNKNOWN";
}

inline std::string Status::ToString() const {
  if (ok()) return "OK";
  return std::string(StatusCodeName(code_)) + ": " + message_;
}

inline std::ostream& operator<<(std::ostream& os, const Status& s) { return os << s.ToString(); }

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_STATUS_H_
