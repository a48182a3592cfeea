// Helpers shared by the multi-process benchmarks (`dtd3 bench transport |
// weights | e2e`): JSON result lines, per-case configurations, child
// processes and the small files children hand their results back in.
//
// Child processes are always fresh executables (fork + exec of this binary),
// never a bare fork of a process that may already run Fast DDS threads.
// A benchmark re-executes itself as `<self> bench <name>` with the
// environment variable kChildEnv holding "key=value key=value ..." (no
// spaces inside values); the Run*Bench entry point sees it and runs the
// child role instead of the benchmark. Every child's stdout and stderr go
// to a log file, so `out` only ever carries the JSON lines.
//
// Every wait here is bounded; ChildSet reaps (TERM, then KILL) whatever is
// still running when it goes out of scope. Not thread-safe.
#ifndef DTD3_APP_BENCH_BENCH_UTIL_H_
#define DTD3_APP_BENCH_BENCH_UTIL_H_

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "common/util/clock.h"
#include "common/util/json_fields.h"
#include "idl/config.pb.h"

namespace dtd3::bench {

inline constexpr const char* kChildEnv = "DTD3_BENCH_CHILD";
using ChildArgs = std::map<std::string, std::string>;

using util::JsonNumber;  // the number after "key": in a flat JSON object
using util::WallNanos;   // CLOCK_REALTIME ns, comparable across processes
// Path of this executable (/proc/self/exe).
std::string SelfExe();
// CPU seconds (user + system) used so far by a live process; -1 if unknown.
double ProcessCpuSeconds(pid_t pid);
// CPU seconds used so far by this process.
double SelfCpuSeconds();
// Resident memory (VmRSS) of a live process, bytes; -1 if unknown.
int64_t ProcessResidentBytes(pid_t pid);
// p in [0, 1], nearest-rank on a copy; 0 for an empty vector.
double Percentile(std::vector<double> v, double p);

// One result line: {"bench": "...", "metric": "...", "value": ..., "unit": "...", case fields...}.
class JsonLine {
 public:
  JsonLine(const std::string& bench, const std::string& metric, double value, const std::string& unit);
  JsonLine& Str(const std::string& key, const std::string& value);  // JSON-escaped
  JsonLine& Num(const std::string& key, double value);
  JsonLine& Int(const std::string& key, int64_t value);
  JsonLine& Bool(const std::string& key, bool value);
  // Writes the line and flushes.
  void Emit(std::ostream& out) const;

 private:
  std::string text_;
};

// A fresh directory /tmp/dtd3-bench-<tag>-XXXXXX (kept for its logs).
std::string MakeTempDir(const std::string& tag);
// `base` on DDS domain `domain` and namespace `ns` (unique per case), with
// run_dir `dir` and a status every `status_s`; no budgets.
config::Config CaseConfig(const config::Config& base, int domain, const std::string& ns, const std::string& dir,
                          double status_s);
// Writes the text-format config to <dir>/config.textproto; returns the path.
std::string WriteConfig(const config::Config& config, const std::string& dir);

// Child side: the arguments in kChildEnv, if this process is a bench child.
std::optional<ChildArgs> ChildArgsFromEnv();
// Writes `text` to `path` atomically (temp file + rename). False on failure.
bool WriteFileAtomic(const std::string& path, const std::string& text);
// "key value" lines -> map; missing file -> empty map.
std::map<std::string, double> ReadKeyValues(const std::string& path);
// Every number in the file, in order.
std::vector<double> ReadNumbers(const std::string& path);

// Parent side: children that are reaped for sure.
class ChildSet {
 public:
  ChildSet() = default;
  ~ChildSet();  // TERM + 5 s + KILL for any still running
  ChildSet(const ChildSet&) = delete;
  ChildSet& operator=(const ChildSet&) = delete;

  // fork + execve(argv) with `args` in kChildEnv (none if empty) and
  // stdout/stderr appended to `log_path`. Returns an index. Throws
  // std::runtime_error if fork fails.
  int Spawn(const std::vector<std::string>& argv, const ChildArgs& args, const std::string& log_path);
  // `<self> bench <bench>` as a child role.
  int SpawnSelf(const std::string& bench, const ChildArgs& args, const std::string& log_path);
  // True if child i has exited (reaps it without blocking).
  bool Exited(int i);
  // Waits up to `timeout` for child i; then TERM, 5 s, KILL. Returns its
  // exit status (128 + signal if killed by one).
  int Wait(int i, std::chrono::milliseconds timeout);
  // SIGTERM to child i without waiting.
  void Terminate(int i);
  // SIGTERM to child i, then Wait(i, timeout).
  int Stop(int i, std::chrono::milliseconds timeout);
  pid_t pid(int i) const { return kids_[i].pid; }

 private:
  struct Kid {
    pid_t pid = -1;
    bool running = false;
    int status = 0;
  };
  std::vector<Kid> kids_;
};

// dup2's stdout and stderr to a log file for the lifetime of the object
// (so that children started meanwhile, e.g. by app::Supervisor, inherit it).
class RedirectOutput {
 public:
  explicit RedirectOutput(const std::string& log_path);
  ~RedirectOutput();
  RedirectOutput(const RedirectOutput&) = delete;
  RedirectOutput& operator=(const RedirectOutput&) = delete;

 private:
  int saved_out_ = -1;
  int saved_err_ = -1;
};

}  // namespace dtd3::bench

#endif  // DTD3_APP_BENCH_BENCH_UTIL_H_
