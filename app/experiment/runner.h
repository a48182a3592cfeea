// Runs the cells of an experiment (plan.h) into OUT/cells/<cell id>/:
//   run/            the training run (`dtd3 launch --run-dir`), kept
//   launch.log      its output; eval_<scenario>.log, eval/<scenario>.json
//   done            written last: the cell is finished and is skipped on a
//                   rerun
//   failed          the reason, after a failed retry; the rerun tries again
// A training cell whose run stopped before its budget (an interrupt) is
// relaunched in the same directory, so the learner resumes from its
// checkpoint; one whose checkpoint already holds its budget is evaluated.
// A failed launch or eval is retried once. Processes go through an
// Executor, so the tests can stand in for `dtd3`.
#ifndef DTD3_APP_EXPERIMENT_RUNNER_H_
#define DTD3_APP_EXPERIMENT_RUNNER_H_

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "app/experiment/plan.h"

namespace dtd3::app::experiment {

class Executor {
 public:
  virtual ~Executor() = default;
  // Runs argv (argv[0] the program) to its end, stdout and stderr to
  // `log_path`; calls `tick` about once a second meanwhile. Returns the
  // exit status (128 + signal if killed; 127 if it could not start).
  virtual int Run(const std::vector<std::string>& argv, const std::string& log_path,
                  const std::function<void()>& tick) = 0;
};

// fork + exec; on util::StopRequested() the child gets SIGTERM (the
// launcher stops its roles and keeps the checkpoint).
class ProcessExecutor : public Executor {
 public:
  explicit ProcessExecutor(std::function<bool()> stop_requested) : stop_requested_(std::move(stop_requested)) {}
  int Run(const std::vector<std::string>& argv, const std::string& log_path,
          const std::function<void()>& tick) override;

 private:
  std::function<bool()> stop_requested_;
};

struct RunnerOptions {
  std::string dtd3;     // the executable
  std::string out_dir;  // OUT
  int actors = 2;
  int eval_episodes = 200;
  uint64_t eval_seed = 1;
  std::function<bool()> stop_requested = [] { return false; };
  std::function<void(const std::string&)> progress = [](const std::string&) {};  // one line each
};

// Per cell: the budget its run must reach (the learner's updates), for
// telling a finished run from an interrupted one and for progress.
struct PlannedCell {
  Cell cell;
  int64_t budget_updates = 0;  // 0: no update budget (a time budget)
};

struct RunSummary {
  int done = 0;                     // finished, now or before
  int skipped = 0;                  // of those, finished before this run, nothing run now
  int reevaluated = 0;              // of those, trained before, evaluated on a new scenario now
  std::vector<std::string> failed;  // "cell id: reason"
  bool interrupted = false;
};

// The DDS domain ([100, 199]) and namespace of one cell: a hash of the
// output directory and the cell id, so two experiments can run side by side.
int CellDomain(const std::string& out_dir, const std::string& cell_id);
std::string CellNamespace(const std::string& out_dir, const std::string& cell_id);

// The learner's latest update count in a run's metrics.jsonl (its last
// learner status line), -1 if none yet.
int64_t LatestLearnerUpdates(const std::string& metrics_path);

// The updates a checkpoint's manifest records, -1 without one.
int64_t CheckpointUpdates(const std::string& checkpoint_dir);

// A cell's directory, OUT/cells/<id>; whether it holds `done` (the cell is
// finished); its `dtd3 eval` report on a scenario, <cell dir>/eval/<scenario>.json.
std::string CellDir(const std::string& out_dir, const std::string& cell_id);
bool CellDone(const std::string& out_dir, const std::string& cell_id);
std::string ReportPath(const std::string& out_dir, const std::string& cell_id, const std::string& scenario);
// The evaluation scenarios of `cell` that have no report yet.
std::vector<std::string> MissingReports(const std::string& out_dir, const Cell& cell);

RunSummary RunCells(const std::vector<PlannedCell>& cells, const RunnerOptions& options, Executor* executor);

// The `dtd3 eval` command line of `cell` (its directory `cell_dir`) on
// `scenario`: `episodes` episodes of options.eval_seed, the cell's planner
// or its run's checkpoint, the scenario's settings and the cell's agent and
// perception settings (not its run.* ones). The caller adds --report or
// --render.
std::vector<std::string> EvalCommand(const Cell& cell, const Scenario& scenario, const RunnerOptions& options,
                                     const std::string& cell_dir, int episodes);

}  // namespace dtd3::app::experiment

#endif  // DTD3_APP_EXPERIMENT_RUNNER_H_
