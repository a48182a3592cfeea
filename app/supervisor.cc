#include "app/supervisor.h"

#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <stdexcept>
#include <thread>

namespace dtd3::app {

std::string DescribeExit(const ChildProcess& c) {
  if (c.term_signal != 0) {
    return "killed by signal " + std::to_string(c.term_signal) + " (" + strsignal(c.term_signal) + ")";
  }
  return "exited with status " + std::to_string(c.exit_code);
}

std::vector<int> AllowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  }
  return cpus;
}

pid_t Supervisor::Spawn(const std::vector<std::string>& argv, const std::vector<int>& cpus) {
  if (argv.empty()) throw std::runtime_error("Supervisor: empty argv");
  cpu_set_t set;  // built before fork: the child only makes the call
  CPU_ZERO(&set);
  for (int c : cpus) {
    if (c >= 0 && c < CPU_SETSIZE) CPU_SET(c, &set);
  }
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed: " + std::string(std::strerror(errno)));
  if (pid == 0) {
    // Child: a fresh signal disposition, then the role. If the supervisor
    // dies (even by SIGKILL) the child is told to stop, so no orphaned role
    // keeps running.
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (!cpus.empty()) sched_setaffinity(0, sizeof set, &set);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

int Supervisor::Start(const std::string& name, bool essential, const std::vector<std::string>& argv,
                      const std::vector<int>& cpus) {
  ChildProcess c;
  c.name = name;
  c.essential = essential;
  c.argv = argv;
  c.cpus = cpus;
  c.pid = Spawn(argv, cpus);
  c.running = true;
  c.starts = 1;
  children_.push_back(c);
  return static_cast<int>(children_.size()) - 1;
}

void Supervisor::Restart(int index) {
  ChildProcess& c = children_.at(static_cast<size_t>(index));
  if (c.running) throw std::runtime_error("Supervisor::Restart: " + c.name + " is still running");
  c.pid = Spawn(c.argv, c.cpus);
  c.running = true;
  c.exit_code = 0;
  c.term_signal = 0;
  c.stop_requested = false;
  ++c.starts;
}

std::vector<int> Supervisor::Poll() {
  std::vector<int> exited;
  for (size_t i = 0; i < children_.size(); ++i) {
    ChildProcess& c = children_[i];
    if (!c.running) continue;
    int status = 0;
    const pid_t r = waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) {
      c.running = false;
      c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      c.term_signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
      exited.push_back(static_cast<int>(i));
    }
  }
  return exited;
}

bool Supervisor::Stop(const std::string& prefix, std::chrono::milliseconds timeout,
                      const std::function<void()>& while_waiting) {
  auto matches = [&](const ChildProcess& c) { return c.name.compare(0, prefix.size(), prefix) == 0; };
  for (ChildProcess& c : children_) {
    if (c.running && matches(c)) {
      kill(c.pid, SIGTERM);
      c.stop_requested = true;
    }
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    Poll();
    bool any = false;
    for (const ChildProcess& c : children_) any = any || (c.running && matches(c));
    if (!any) return true;
    if (while_waiting) {
      while_waiting();
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  bool clean = true;
  for (ChildProcess& c : children_) {
    if (c.running && matches(c)) {
      kill(c.pid, SIGKILL);
      clean = false;
    }
  }
  for (ChildProcess& c : children_) {
    if (c.running && matches(c)) {
      int status = 0;
      waitpid(c.pid, &status, 0);
      c.running = false;
      c.exit_code = 128 + SIGKILL;
      c.term_signal = SIGKILL;
    }
  }
  return clean;
}

}  // namespace dtd3::app
