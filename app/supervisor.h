// Supervisor: starts role processes (fork + exec of this executable) and
// stops them in order. Transport-free; `dtd3 launch` adds the DDS status
// watch and the budgets on top.
// Not thread-safe; one supervisor per launcher process.
#ifndef DTD3_APP_SUPERVISOR_H_
#define DTD3_APP_SUPERVISOR_H_

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace dtd3::app {

struct ChildProcess {
  std::string name;        // "replay", "learner", "actor-3"
  bool essential = false;  // the run cannot go on without it
  pid_t pid = -1;
  bool running = false;
  int exit_code = 0;    // valid once !running; 128 + signal if killed
  int term_signal = 0;  // valid once !running; the signal that killed it, 0 if it exited
  bool stop_requested = false;
  std::vector<std::string> argv;  // how it was started (Restart starts it so again)
  std::vector<int> cpus;          // the CPUs it may run on; empty: the supervisor's own
  int starts = 0;                 // 1 + restarts
};

// "exited with status 3", "killed by signal 9 (Killed)".
std::string DescribeExit(const ChildProcess& c);

// The CPUs this process may run on (sched_getaffinity), in order.
std::vector<int> AllowedCpus();

class Supervisor {
 public:
  // Starts `argv` (argv[0] is the program path), on `cpus` if not empty
  // (sched_setaffinity in the child before exec; a CPU the system refuses
  // leaves the child on the supervisor's CPUs). Throws std::runtime_error.
  int Start(const std::string& name, bool essential, const std::vector<std::string>& argv,
            const std::vector<int>& cpus = {});
  // Reaps exited children without blocking; returns indices that exited now.
  std::vector<int> Poll();
  // Starts child `index`, which must have exited, again with its argv: a
  // new pid in the same slot. Throws std::runtime_error.
  void Restart(int index);
  // SIGTERM to the children matching `prefix`, then waits up to `timeout`
  // for them, then SIGKILL. Returns false if any had to be killed.
  // `while_waiting`, if set, runs between polls instead of a 20 ms sleep and
  // must return within about that (e.g. drain a status reader meanwhile).
  bool Stop(const std::string& prefix, std::chrono::milliseconds timeout,
            const std::function<void()>& while_waiting = {});
  const std::vector<ChildProcess>& children() const { return children_; }

 private:
  static pid_t Spawn(const std::vector<std::string>& argv, const std::vector<int>& cpus);
  std::vector<ChildProcess> children_;
};

}  // namespace dtd3::app

#endif  // DTD3_APP_SUPERVISOR_H_
