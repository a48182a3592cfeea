#include "app/supervisor.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <stdexcept>
#include <thread>

namespace dtd3::app {

int Supervisor::Start(const std::string& name, bool essential, const std::vector<std::string>& argv) {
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
    execv(args[0], args.data());
    _exit(127);
  }
  ChildProcess c;
  c.name = name;
  c.essential = essential;
  c.pid = pid;
  c.running = true;
  children_.push_back(c);
  return static_cast<int>(children_.size()) - 1;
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
      exited.push_back(static_cast<int>(i));
    }
  }
  return exited;
}

bool Supervisor::Stop(const std::string& prefix, std::chrono::milliseconds timeout) {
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
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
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
    }
  }
  return clean;
}

}  // namespace dtd3::app
