#include "app/bench/bench_util.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "common/config/config.h"

extern char** environ;

namespace dtd3::bench {

std::string SelfExe() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this executable: " + ec.message());
  return p.string();
}

double ProcessCpuSeconds(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(f, line)) return -1;
  const auto close_paren = line.rfind(')');  // the command name may hold spaces
  if (close_paren == std::string::npos) return -1;
  std::istringstream in(line.substr(close_paren + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && in >> field; ++i) {  // fields 14 and 15: utime, stime
    if (i == 14) utime = std::strtod(field.c_str(), nullptr);
    if (i == 15) stime = std::strtod(field.c_str(), nullptr);
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double SelfCpuSeconds() { return ProcessCpuSeconds(getpid()); }

int64_t ProcessResidentBytes(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (f >> key) {
    if (key == "VmRSS:") {
      int64_t kb = -1;
      f >> kb;
      return kb < 0 ? -1 : kb * 1024;
    }
    std::string rest;
    std::getline(f, rest);
  }
  return -1;
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(p * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

JsonLine::JsonLine(const std::string& bench, const std::string& metric, double value, const std::string& unit) {
  Str("bench", bench).Str("metric", metric).Num("value", value).Str("unit", unit);
}

JsonLine& JsonLine::Str(const std::string& key, const std::string& value) {
  std::string escaped;  // values may be error messages: escape what JSON requires
  for (const char ch : value) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      escaped += '\\';
      escaped += ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      escaped += buf;
    } else {
      escaped += ch;
    }
  }
  text_ += (text_.empty() ? "" : ", ") + ("\"" + key + "\": \"" + escaped + "\"");
  return *this;
}

JsonLine& JsonLine::Num(const std::string& key, double value) {
  char buf[64];
  if (!std::isfinite(value)) {
    std::snprintf(buf, sizeof buf, "null");
  } else if (std::fabs(value) >= 1000 || value == std::floor(value)) {
    std::snprintf(buf, sizeof buf, "%.0f", value);
  } else {
    std::snprintf(buf, sizeof buf, "%.4g", value);
  }
  text_ += (text_.empty() ? "" : ", ") + ("\"" + key + "\": " + buf);
  return *this;
}

JsonLine& JsonLine::Int(const std::string& key, int64_t value) {
  text_ += (text_.empty() ? "" : ", ") + ("\"" + key + "\": " + std::to_string(value));
  return *this;
}

JsonLine& JsonLine::Bool(const std::string& key, bool value) {
  text_ += (text_.empty() ? "" : ", ") + ("\"" + key + "\": " + (value ? "true" : "false"));
  return *this;
}

void JsonLine::Emit(std::ostream& out) const {
  out << "{" << text_ << "}\n";
  out.flush();
}

std::string MakeTempDir(const std::string& tag) {
  std::string pattern = "/tmp/dtd3-bench-" + tag + "-XXXXXX";
  if (mkdtemp(pattern.data()) == nullptr)
    throw std::runtime_error("mkdtemp failed: " + std::string(std::strerror(errno)));
  return pattern;
}

config::Config CaseConfig(const config::Config& base, int domain, const std::string& ns, const std::string& dir,
                          double status_s) {
  config::Config c = base;
  c.mutable_transport()->set_domain_id(domain);
  c.mutable_transport()->set_run_namespace(ns);
  c.mutable_run()->set_run_dir(dir);
  c.mutable_run()->set_status_period_s(status_s);
  c.mutable_run()->set_budget_env_steps(0);
  c.mutable_run()->set_budget_updates(0);
  c.mutable_run()->set_budget_seconds(0);
  c.mutable_actor()->set_max_env_steps_per_s(0);  // benchmarks measure unpaced actors
  c.mutable_replay()->set_samples_per_insert(0);   // and no insert credits: the system's capacity
  c.mutable_replay()->set_snapshot(false);         // nor snapshots: they would only lengthen the stop
  return c;
}

std::string WriteConfig(const config::Config& config, const std::string& dir) {
  config::Validate(config);
  const std::string path = dir + "/config.textproto";
  if (!WriteFileAtomic(path, "# Written by dtd3 bench.\n" + config::ToText(config))) {
    throw std::runtime_error("cannot write " + path);
  }
  return path;
}

std::optional<ChildArgs> ChildArgsFromEnv() {
  const char* env = std::getenv(kChildEnv);
  if (env == nullptr) return std::nullopt;
  ChildArgs args;
  std::istringstream in(env);
  std::string item;
  while (in >> item) {
    const auto eq = item.find('=');
    if (eq != std::string::npos) args[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return args;
}

bool WriteFileAtomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << text;
    if (!f) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

std::map<std::string, double> ReadKeyValues(const std::string& path) {
  std::map<std::string, double> kv;
  std::ifstream f(path);
  std::string key;
  double v = 0;
  while (f >> key >> v) kv[key] = v;
  return kv;
}

std::vector<double> ReadNumbers(const std::string& path) {
  std::vector<double> v;
  std::ifstream f(path);
  double x = 0;
  while (f >> x) v.push_back(x);
  return v;
}

ChildSet::~ChildSet() {
  for (size_t i = 0; i < kids_.size(); ++i) {
    if (kids_[i].running) Stop(static_cast<int>(i), std::chrono::seconds(5));
  }
}

int ChildSet::Spawn(const std::vector<std::string>& argv, const ChildArgs& args, const std::string& log_path) {
  // Everything the child needs is built before fork (only async-signal-safe
  // calls between fork and exec).
  std::vector<char*> cargv;
  for (const auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  std::vector<std::string> env_strings;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, kChildEnv, std::strlen(kChildEnv)) != 0) env_strings.emplace_back(*e);
  }
  env_strings.emplace_back("OPENBLAS_NUM_THREADS=1");
  if (!args.empty()) {
    std::string spec = std::string(kChildEnv) + "=";
    for (const auto& [k, v] : args) spec += k + "=" + v + " ";
    env_strings.push_back(spec);
  }
  std::vector<char*> cenv;
  for (auto& s : env_strings) cenv.push_back(s.data());
  cenv.push_back(nullptr);
  const int log_fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd < 0) throw std::runtime_error("cannot open " + log_path);
  const pid_t pid = fork();
  if (pid < 0) {
    close(log_fd);
    throw std::runtime_error("fork failed: " + std::string(std::strerror(errno)));
  }
  if (pid == 0) {
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    prctl(PR_SET_PDEATHSIG, SIGTERM);  // no orphan outlives a killed bench
    dup2(log_fd, 1);
    dup2(log_fd, 2);
    execve(cargv[0], cargv.data(), cenv.data());
    _exit(127);
  }
  close(log_fd);
  kids_.push_back(Kid{pid, true, 0});
  return static_cast<int>(kids_.size()) - 1;
}

int ChildSet::SpawnSelf(const std::string& bench, const ChildArgs& args, const std::string& log_path) {
  return Spawn({SelfExe(), "bench", bench}, args, log_path);
}

bool ChildSet::Exited(int i) {
  Kid& k = kids_[i];
  if (!k.running) return true;
  int status = 0;
  if (waitpid(k.pid, &status, WNOHANG) == k.pid) {
    k.running = false;
    k.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  return !k.running;
}

int ChildSet::Wait(int i, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!Exited(i) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (Exited(i)) return kids_[i].status;
  kill(kids_[i].pid, SIGTERM);
  const auto kill_at = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!Exited(i) && std::chrono::steady_clock::now() < kill_at) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!Exited(i)) {
    kill(kids_[i].pid, SIGKILL);
    int status = 0;
    waitpid(kids_[i].pid, &status, 0);
    kids_[i].running = false;
    kids_[i].status = 128 + SIGKILL;
  }
  return kids_[i].status;
}

void ChildSet::Terminate(int i) {
  if (!Exited(i)) kill(kids_[i].pid, SIGTERM);
}

int ChildSet::Stop(int i, std::chrono::milliseconds timeout) {
  if (!Exited(i)) kill(kids_[i].pid, SIGTERM);
  return Wait(i, timeout);
}

RedirectOutput::RedirectOutput(const std::string& log_path) {
  std::fflush(stdout);
  std::fflush(stderr);
  const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot open " + log_path);
  saved_out_ = fcntl(1, F_DUPFD_CLOEXEC, 0);
  saved_err_ = fcntl(2, F_DUPFD_CLOEXEC, 0);
  dup2(fd, 1);
  dup2(fd, 2);
  close(fd);
}

RedirectOutput::~RedirectOutput() {
  std::fflush(stdout);
  std::fflush(stderr);
  dup2(saved_out_, 1);
  dup2(saved_err_, 2);
  close(saved_out_);
  close(saved_err_);
}

}  // namespace dtd3::bench
