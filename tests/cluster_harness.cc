#include "tests/cluster_harness.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/config/config.h"
#include "common/dds/endpoints.h"
#include "common/util/json_fields.h"
#include "idl/dds/wirePubSubTypes.h"

namespace dtd3::testing {

namespace {
int g_runs = 0;
}

TestRun::TestRun(const std::string& name) {
  char templ[] = "/tmp/dtd3_test_XXXXXX";
  dir = mkdtemp(templ);
  // Domain ids 1..231 spread by pid and a per-process counter: parallel test
  // processes practically never share one, and the namespace (with the pid)
  // keeps them apart even if they do.
  domain_id = 1 + static_cast<int>((getpid() * 7 + g_runs++ * 13) % 230);
  run_namespace = "t" + std::to_string(getpid()) + "_" + name;
}

namespace {

// Directories of passed runs, removed when the test program exits: a
// fixture stops its processes in TearDown, after the test body's TestRun is
// gone, and their stop-time checkpoint and snapshot would recreate a
// directory removed at once.
std::vector<std::string>& DirsToRemove() {
  static auto* dirs = new std::vector<std::string>;
  static const bool registered = [] {
    std::atexit([] {
      for (const std::string& d : DirsToRemove()) {
        std::error_code ec;
        std::filesystem::remove_all(d, ec);
      }
    });
    return true;
  }();
  (void)registered;
  return *dirs;
}

}  // namespace

TestRun::~TestRun() {
  if (::testing::Test::HasFailure()) {
    std::fprintf(stderr, "test run kept for diagnosis: %s\n", dir.c_str());
    return;
  }
  DirsToRemove().push_back(dir);
}

double WaitForNewLearnerIncarnation(const StatusWatcher& status, double old_incarnation,
                                    std::chrono::milliseconds timeout) {
  double incarnation = -1;
  const bool newer = StatusWatcher::WaitFor(
      [&] {
        incarnation = status.Number("learner", 0, "weights_incarnation");
        return incarnation > old_incarnation && status.Number("learner", 0, "weights_version") >= 1;
      },
      timeout);
  return newer ? incarnation : -1;
}

std::string TestRun::WriteConfig(const std::string& preset, const std::vector<std::string>& overrides) {
  std::vector<std::string> all = {"transport.domain_id=" + std::to_string(domain_id),
                                  "transport.run_namespace=" + run_namespace, "run.run_dir=" + dir};
  all.insert(all.end(), overrides.begin(), overrides.end());
  config = config::LoadConfig(SourceDir() + "/deploy/configs/" + preset + ".textproto", all);
  const std::string path = dir + "/config.textproto";
  std::ofstream(path) << config::ToText(config);
  return path;
}

StatusWatcher::StatusWatcher(const config::TransportConfig& transport)
    : dds_(std::make_unique<dds::DdsContext>(transport, "test-watcher")) {
  thread_ = std::thread([this] {
    dds::TypedReader<wire::Status, wire::StatusPubSubType> reader(dds_.get(), dds::topics::kStatus);
    while (!stop_) {
      reader.Take(
          [&](wire::Status& s) {
            util::MutexLock lock(mu_);
            const std::string key = s.role() + "/" + std::to_string(s.id());
            latest_[key] = s.json();
            identity_[key] = ProcessIdentity{s.host(), s.pid(), s.incarnation(), s.seq_no()};
          },
          std::chrono::milliseconds(50));
    }
  });
}

StatusWatcher::~StatusWatcher() {
  stop_ = true;
  thread_.join();
}

std::string StatusWatcher::Latest(const std::string& role, int id) const {
  util::MutexLock lock(mu_);
  auto it = latest_.find(role + "/" + std::to_string(id));
  return it == latest_.end() ? "" : it->second;
}

ProcessIdentity StatusWatcher::Identity(const std::string& role, int id) const {
  util::MutexLock lock(mu_);
  auto it = identity_.find(role + "/" + std::to_string(id));
  return it == identity_.end() ? ProcessIdentity{} : it->second;
}

double StatusWatcher::Number(const std::string& role, int id, const std::string& key, double fallback) const {
  const std::string json = Latest(role, id);
  return json.empty() ? fallback : util::JsonNumber(json, key, fallback);
}

bool StatusWatcher::WaitFor(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!condition()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

std::string DtdBin() { return DTD3_BIN; }
std::string SourceDir() { return DTD3_SOURCE_DIR; }

double LastNumberAfter(const std::string& path, const std::string& prefix) {
  std::ifstream in(path);
  std::string line;
  double value = -1;
  while (std::getline(in, line)) {
    const auto at = line.rfind(prefix);
    if (at != std::string::npos) value = std::strtod(line.c_str() + at + prefix.size(), nullptr);
  }
  return value;
}

namespace {
Result RunShell(const std::string& cmd) {
  Result r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}
}  // namespace

Result RunDtd3(const std::string& args) { return RunShell(DtdBin() + " " + args + " 2>&1"); }

Result RunDtd3Stdout(const std::string& args, int timeout_s) {
  return RunShell("timeout " + std::to_string(timeout_s) + " " + DtdBin() + " " + args);
}

namespace {
// The raw text of a JSON value after "key": (up to , or }).
std::string RawField(const std::string& line, const std::string& key) {
  const std::string needle = "\"" + key + "\":";
  const auto at = line.find(needle);
  if (at == std::string::npos) return "";
  const auto from = at + needle.size();
  return line.substr(from, line.find_first_of(",}", from) - from);
}

}  // namespace

std::map<std::string, std::set<uint64_t>> StatusSeqsByProcess(const std::string& metrics_path) {
  std::map<std::string, std::set<uint64_t>> seqs;
  std::ifstream in(metrics_path);
  std::string line;
  while (std::getline(in, line)) {
    const std::string process =
        RawField(line, "role") + "/" + RawField(line, "id") + "/" + RawField(line, "incarnation");
    seqs[process].insert(std::stoull(RawField(line, "seq_no")));
  }
  return seqs;
}

::testing::AssertionResult EveryStatusRecorded(const std::string& metrics_path) {
  const auto seqs = StatusSeqsByProcess(metrics_path);
  if (seqs.empty()) return ::testing::AssertionFailure() << "no status in " << metrics_path;
  for (const auto& [process, s] : seqs) {
    const uint64_t last = *s.rbegin();
    if (s.size() != last + 1) {
      return ::testing::AssertionFailure() << process << ": " << s.size() << " statuses recorded of seq_no 0.." << last;
    }
  }
  return ::testing::AssertionSuccess() << seqs.size() << " processes";
}

int RunCommand(const std::vector<std::string>& argv, double timeout_s) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    execv(args[0], args.data());
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() >= deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace dtd3::testing
