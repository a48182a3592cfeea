// What the in-process service tests share (replay_server/, learner/ and
// actor/ *_service_test.cc): a bounded poll, and a run key in a temporary
// file. Tests only.
#ifndef DTD3_COMMON_DDS_SERVICE_TEST_UTIL_H_
#define DTD3_COMMON_DDS_SERVICE_TEST_UTIL_H_

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>

#include "common/dds/weights_signature.h"

namespace dtd3::dds::testing {

// Polls `done` every 2 ms for up to `timeout`; false if it never held.
inline bool WaitUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

// A fresh weights key (WeightsKey::Create) in the temporary directory,
// removed again when this goes.
class TempWeightsKeyFile {
 public:
  explicit TempWeightsKeyFile(const std::string& name)
      : path_((std::filesystem::temp_directory_path() / (name + "_" + std::to_string(getpid()) + ".key")).string()) {
    std::filesystem::remove(path_);
    WeightsKey::Create(path_);
  }
  ~TempWeightsKeyFile() { std::filesystem::remove(path_); }
  TempWeightsKeyFile(const TempWeightsKeyFile&) = delete;
  TempWeightsKeyFile& operator=(const TempWeightsKeyFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace dtd3::dds::testing

#endif  // DTD3_COMMON_DDS_SERVICE_TEST_UTIL_H_
