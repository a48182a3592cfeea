// Helpers for multi-process tests: real `dtd3` processes on a DDS domain and
// namespace unique to the test, watched through their status topic.
// Every wait is bounded; every child is stopped and reaped by the
// Supervisor's owner (ClusterFixture, below) even when an assertion fails.
#ifndef DTD3_TESTS_CLUSTER_HARNESS_H_
#define DTD3_TESTS_CLUSTER_HARNESS_H_

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "app/supervisor.h"
#include "common/util/mutex.h"
#include "idl/config.pb.h"

namespace dtd3::dds {
class DdsContext;
}

namespace dtd3::testing {

// A fresh temporary directory, a unique domain id and namespace.
struct TestRun {
  explicit TestRun(const std::string& name);
  // The directory is removed when the test program exits (its processes
  // are stopped by then), unless the test failed (then its logs stay).
  ~TestRun();
  std::string dir;
  int domain_id = 0;
  std::string run_namespace;
  // `preset` (e.g. "s1d1"), the test's transport and run dir, then extra
  // overrides; written to <dir>/config.textproto, whose path is returned.
  std::string WriteConfig(const std::string& preset, const std::vector<std::string>& overrides);
  config::Config config;  // what WriteConfig wrote
};

// Who sent a status (idl/wire.idl, "Process identity").
struct ProcessIdentity {
  std::string host;
  uint32_t pid = 0;
  uint64_t incarnation = 0;
  uint64_t seq_no = 0;  // of the latest status
};

// Latest status JSON per (role, id), collected by a background thread.
class StatusWatcher {
 public:
  explicit StatusWatcher(const config::TransportConfig& transport);
  ~StatusWatcher();
  // "" if that process has not reported yet.
  std::string Latest(const std::string& role, int id) const;
  double Number(const std::string& role, int id, const std::string& key, double fallback = -1) const;
  // The sender of that latest status (pid 0 if none yet).
  ProcessIdentity Identity(const std::string& role, int id) const;
  // Polls `condition` every 20 ms until it holds or `timeout` passes.
  static bool WaitFor(const std::function<bool()>& condition, std::chrono::milliseconds timeout);

 private:
  std::unique_ptr<dds::DdsContext> dds_;
  std::atomic<bool> stop_{false};
  mutable util::Mutex mu_;
  std::map<std::string, std::string> latest_ GUARDED_BY(mu_);
  std::map<std::string, ProcessIdentity> identity_ GUARDED_BY(mu_);
  std::thread thread_;
};

// Waits until learner 0 publishes bundles of an incarnation newer than
// `old_incarnation` (a restarted learner's first one); returns that
// incarnation, or -1 when `timeout` passes first.
double WaitForNewLearnerIncarnation(const StatusWatcher& status, double old_incarnation,
                                    std::chrono::milliseconds timeout);

// The dtd3 executable of this build, and the source tree.
std::string DtdBin();
std::string SourceDir();

// The last number following `prefix` in a text file (e.g. a log), or -1.
double LastNumberAfter(const std::string& path, const std::string& prefix);

// metrics.jsonl (written by dtd3 launch): the status sequence numbers
// recorded per process, keyed "\"role\"/id/incarnation".
std::map<std::string, std::set<uint64_t>> StatusSeqsByProcess(const std::string& metrics_path);
// Every process's statuses 0..last are in metrics.jsonl, none missing.
::testing::AssertionResult EveryStatusRecorded(const std::string& metrics_path);

// Runs a command, returns its exit status (bounded by `timeout_s`).
int RunCommand(const std::vector<std::string>& argv, double timeout_s);

// Runs `dtd3 <args>` through the shell and collects what it prints.
struct Result {
  int status = -1;
  std::string output;  // stdout and stderr
};
Result RunDtd3(const std::string& args);
// As RunDtd3, bounded by `timeout_s`, collecting stdout only (stderr is left
// to the test's log), for commands whose output is parsed (JSON).
Result RunDtd3Stdout(const std::string& args, int timeout_s);

// Small, fast cluster settings for multi-process tests: frequent status,
// early sampling, paced actors, a small MLP (these tests are about the
// service, not the network; learning_test trains the default one).
inline const std::vector<std::string>& FastClusterSettings() {
  static const std::vector<std::string> settings = {
      "run.status_period_s=0.2",        "run.budget_env_steps=0", "replay.min_size_to_sample=300",
      "actor.warmup_steps=200",         "actor.num_envs=4",       "actor.batch_transitions=32",
      "actor.max_env_steps_per_s=1500", "agent.hidden=64",        "agent.network=MLP",
      "learner.publish_every_updates=20", "learner.checkpoint_every_s=600"};
  return settings;
}

// The base of a multi-process test's fixture: it owns the Supervisor of the
// test's processes and stops them (10 s of grace, then SIGKILL) after every
// test, failed or not. `Base` is ::testing::Test or a TestWithParam<T>.
template <typename Base = ::testing::Test>
class ClusterFixture : public Base {
 protected:
  void TearDown() override { sup_.Stop("", std::chrono::seconds(10)); }
  // The command line of `dtd3 <role> --config <config>`.
  static std::vector<std::string> Role(const std::string& role, const std::string& config) {
    return {DtdBin(), role, "--config", config};
  }
  app::Supervisor sup_;
};

}  // namespace dtd3::testing

#endif  // DTD3_TESTS_CLUSTER_HARNESS_H_
