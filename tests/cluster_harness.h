// Helpers for multi-process tests: real `dtd3` processes on a DDS domain and
// namespace unique to the test, watched through their status topic.
// Every wait is bounded; every child is stopped and reaped by the
// Supervisor's owner (ClusterFixture) even when an assertion fails.
#ifndef DTD3_TESTS_CLUSTER_HARNESS_H_
#define DTD3_TESTS_CLUSTER_HARNESS_H_

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "idl/config.pb.h"

namespace dtd3::dds {
class DdsContext;
}

namespace dtd3::testing {

// A fresh temporary directory, a unique domain id and namespace.
struct TestRun {
  explicit TestRun(const std::string& name);
  // Removes the directory unless the test failed (then its logs stay).
  ~TestRun();
  std::string dir;
  int domain_id = 0;
  std::string run_namespace;
  // `preset` (e.g. "s1d1"), the test's transport and run dir, then extra
  // overrides; written to <dir>/config.textproto, whose path is returned.
  std::string WriteConfig(const std::string& preset, const std::vector<std::string>& overrides);
  config::Config config;  // what WriteConfig wrote
};

// Latest status JSON per (role, id), collected by a background thread.
class StatusWatcher {
 public:
  explicit StatusWatcher(const config::TransportConfig& transport);
  ~StatusWatcher();
  // "" if that process has not reported yet.
  std::string Latest(const std::string& role, int id) const;
  double Number(const std::string& role, int id, const std::string& key, double fallback = -1) const;
  // Polls `condition` every 20 ms until it holds or `timeout` passes.
  static bool WaitFor(const std::function<bool()>& condition, std::chrono::milliseconds timeout);

 private:
  std::unique_ptr<dds::DdsContext> dds_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mu_;
  std::map<std::string, std::string> latest_;  // guarded by mu_
  std::thread thread_;
};

// The dtd3 executable of this build, and the source tree.
std::string DtdBin();
std::string SourceDir();

// The last number following `prefix` in a text file (e.g. a log), or -1.
double LastNumberAfter(const std::string& path, const std::string& prefix);

// Runs a command, returns its exit status (bounded by `timeout_s`).
int RunCommand(const std::vector<std::string>& argv, double timeout_s);

// Runs `dtd3 <args>` through the shell and collects what it prints.
struct Result {
  int status = -1;
  std::string output;  // stdout and stderr
};
Result RunDtd3(const std::string& args);

}  // namespace dtd3::testing

#endif  // DTD3_TESTS_CLUSTER_HARNESS_H_
