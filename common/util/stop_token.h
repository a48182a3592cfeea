// A stop flag for one service, checked beside the process-wide one
// (shutdown.h): a service built in a test or embedded in another program
// stops on its own StopSource; a `dtd3` role stops on SIGINT/SIGTERM as
// before. (C++17 has no std::stop_token.)
#ifndef DTD3_COMMON_UTIL_STOP_TOKEN_H_
#define DTD3_COMMON_UTIL_STOP_TOKEN_H_

#include <atomic>
#include <memory>

#include "common/util/shutdown.h"

namespace dtd3::util {

class StopToken {
 public:
  StopToken() = default;  // the process-wide flag only
  explicit StopToken(std::shared_ptr<const std::atomic<bool>> flag) : flag_(std::move(flag)) {}

  bool StopRequested() const {
    return util::StopRequested() || (flag_ != nullptr && flag_->load(std::memory_order_relaxed));
  }

 private:
  std::shared_ptr<const std::atomic<bool>> flag_;
};

class StopSource {
 public:
  StopSource() : flag_(std::make_shared<std::atomic<bool>>(false)) {}
  void RequestStop() { flag_->store(true, std::memory_order_relaxed); }
  StopToken token() const { return StopToken(flag_); }

 private:
  std::shared_ptr<std::atomic<bool>> flag_;
};

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_STOP_TOKEN_H_
