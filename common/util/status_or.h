// StatusOr<T>: a value, or the Status saying why there is none
// (docs/ARCHITECTURE.md, "Errors"). For calls whose expected failures
// (a missing or corrupt file, bad outside input) are returned, not thrown.
// Header-only, like status.h.
//
//   util::StatusOr<Manifest> m = ReadManifest(dir);
//   if (!m.ok()) return m.status();
//   Use(*m);
//
// Reading the value of a failed StatusOr is a bug: it DTD3_CHECKs.
#ifndef DTD3_COMMON_UTIL_STATUS_OR_H_
#define DTD3_COMMON_UTIL_STATUS_OR_H_

#include <optional>
#include <utility>

#include "common/util/check.h"
#include "common/util/status.h"

namespace dtd3::util {

template <typename T>
class StatusOr {
 public:
  // A failure; `status` must not be ok.
  StatusOr(Status status) : status_(std::move(status)) {  // NOLINT: implicit, like absl::StatusOr
    DTD3_CHECK(!status_.ok()) << "StatusOr built from an ok Status without a value";
  }
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT: implicit

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

  T& value() & {
    DTD3_CHECK(ok()) << "value of a failed StatusOr: " << status_.ToString();
    return *value_;
  }
  const T& value() const& {
    DTD3_CHECK(ok()) << "value of a failed StatusOr: " << status_.ToString();
    return *value_;
  }
  T&& value() && {
    DTD3_CHECK(ok()) << "value of a failed StatusOr: " << status_.ToString();
    return std::move(*value_);
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace dtd3::util

// Returns the Status of `expr` from the calling function when it failed.
#define DTD3_RETURN_IF_ERROR(expr)                          \
  do {                                                      \
    if (::dtd3::util::Status dtd3_st_ = (expr); !dtd3_st_.ok()) { \
      return dtd3_st_;                                      \
    }                                                       \
  } while (false)

#endif  // DTD3_COMMON_UTIL_STATUS_OR_H_
