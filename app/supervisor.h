// Supervisor: starts role processes (fork + exec of this executable) and
// stops them in order. Transport-free; `dtd3 launch` adds the DDS status
// watch and the budgets on top.
// Not thread-safe; one supervisor per launcher process.
#ifndef DTD3_APP_SUPERVISOR_H_
#define DTD3_APP_SUPERVISOR_H_

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace dtd3::app {

struct ChildProcess {
  std::string name;        // "replay", "learner", "actor-3"
  bool essential = false;  // the run cannot go on without it
  pid_t pid = -1;
  bool running = false;
  int exit_code = 0;  // valid once !running; 128 + signal if killed
  bool stop_requested = false;
};

class Supervisor {
 public:
  // Starts `argv` (argv[0] is the program path). Throws std::runtime_error.
  int Start(const std::string& name, bool essential, const std::vector<std::string>& argv);
  // Reaps exited children without blocking; returns indices that exited now.
  std::vector<int> Poll();
  // SIGTERM to the children matching `prefix`, then waits up to `timeout`
  // for them, then SIGKILL. Returns false if any had to be killed.
  bool Stop(const std::string& prefix, std::chrono::milliseconds timeout);
  const std::vector<ChildProcess>& children() const { return children_; }

 private:
  std::vector<ChildProcess> children_;
};

}  // namespace dtd3::app

#endif  // DTD3_APP_SUPERVISOR_H_
