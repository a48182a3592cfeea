// runner.h: cells to run directories, resumable.
#include "app/experiment/runner.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/util/fnv1a.h"

namespace dtd3::app::experiment {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
}

std::string Duration(double s) {
  const int64_t t = static_cast<int64_t>(s + 0.5);
  char buf[32];
  if (t >= 3600) {
    std::snprintf(buf, sizeof buf, "%" PRId64 "h%02" PRId64 "m", t / 3600, t / 60 % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%" PRId64 "m%02" PRId64 "s", t / 60, t % 60);
  }
  return buf;
}

}  // namespace

int ProcessExecutor::Run(const std::vector<std::string>& argv, const std::string& log_path,
                         const std::function<void()>& tick) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) return 127;
  if (pid == 0) {
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    execv(args[0], args.data());
    _exit(127);
  }
  bool signalled = false;
  auto last_tick = Clock::now();
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (r < 0) return 127;
    if (stop_requested_ && stop_requested_() && !signalled) {
      kill(pid, SIGTERM);
      signalled = true;
    }
    if (tick && Clock::now() - last_tick >= std::chrono::seconds(1)) {
      tick();
      last_tick = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

int CellDomain(const std::string& out_dir, const std::string& cell_id) {
  return 100 + static_cast<int>(util::Fnv1a(out_dir + "|" + cell_id) % 100);
}

std::string CellNamespace(const std::string& out_dir, const std::string& cell_id) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "ex%016" PRIx64, util::Fnv1a(out_dir + "|" + cell_id));
  return buf;
}

int64_t LatestLearnerUpdates(const std::string& metrics_path) {
  std::ifstream in(metrics_path, std::ios::ate);
  if (!in) return -1;
  const std::streamoff size = in.tellg();
  const std::streamoff from = size > 65536 ? size - 65536 : 0;
  in.seekg(from);
  std::string tail((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto role = tail.rfind("\"role\":\"learner\"");
  if (role == std::string::npos) return -1;
  const auto at = tail.find("\"updates\":", role);
  if (at == std::string::npos) return -1;
  return std::strtoll(tail.c_str() + at + 10, nullptr, 10);
}

std::string CellDir(const std::string& out_dir, const std::string& cell_id) { return out_dir + "/cells/" + cell_id; }

bool CellDone(const std::string& out_dir, const std::string& cell_id) {
  return fs::exists(CellDir(out_dir, cell_id) + "/done");
}

std::string ReportPath(const std::string& out_dir, const std::string& cell_id, const std::string& scenario) {
  return CellDir(out_dir, cell_id) + "/eval/" + scenario + ".json";
}

std::vector<std::string> MissingReports(const std::string& out_dir, const Cell& cell) {
  std::vector<std::string> missing;
  for (const auto& s : cell.eval_scenarios) {
    if (!fs::exists(ReportPath(out_dir, cell.id, s.name))) missing.push_back(s.name);
  }
  return missing;
}

int64_t CheckpointUpdates(const std::string& checkpoint_dir) {
  std::istringstream manifest(ReadFile(checkpoint_dir + "/manifest.txt"));
  std::string key;
  int64_t value = 0;
  while (manifest >> key) {
    if (key == "updates" && manifest >> value) return value;
    std::getline(manifest, key);
  }
  return -1;
}

std::vector<std::string> EvalCommand(const Cell& cell, const Scenario& scenario, const RunnerOptions& o,
                                     const std::string& cell_dir, int episodes) {
  std::vector<std::string> argv = {o.dtd3,       "eval",
                                   "--config",   scenario.config,
                                   "--episodes", std::to_string(episodes),
                                   "--seed",     std::to_string(o.eval_seed)};
  if (cell.planner) {
    argv.insert(argv.end(), {"--policy", cell.row});
  } else {
    argv.insert(argv.end(), {"--checkpoint", cell_dir + "/run/checkpoint"});
  }
  std::vector<std::string> sets = scenario.settings;
  // The agent and perception of the run; its budget and seeds do not matter here.
  for (const auto& set : cell.settings) {
    if (set.rfind("run.", 0) != 0) sets.push_back(set);
  }
  for (const auto& set : sets) argv.insert(argv.end(), {"--set", set});
  return argv;
}

RunSummary RunCells(const std::vector<PlannedCell>& cells, const RunnerOptions& o, Executor* executor) {
  RunSummary summary;
  const auto started = Clock::now();
  double training_s = 0;  // spent training cells in this run
  int trained = 0;        // training cells finished in this run
  int training_left = 0;
  for (const auto& p : cells) training_left += (!p.cell.planner && !CellDone(o.out_dir, p.cell.id));
  const int total = static_cast<int>(cells.size());

  for (size_t i = 0; i < cells.size(); ++i) {
    const Cell& cell = cells[i].cell;
    const std::string dir = CellDir(o.out_dir, cell.id);
    // A finished cell whose plan gained an evaluation scenario (a
    // per-scenario cell now trained for several) is evaluated on the ones
    // it lacks, and not trained again.
    const bool was_done = CellDone(o.out_dir, cell.id);
    auto report = [&](const Scenario& s) { return ReportPath(o.out_dir, cell.id, s.name); };
    if (was_done && MissingReports(o.out_dir, cell).empty()) {
      ++summary.done;
      ++summary.skipped;
      continue;
    }
    if (o.stop_requested()) {
      summary.interrupted = true;
      break;
    }
    fs::create_directories(dir + "/eval");
    fs::remove(dir + "/failed");
    std::string failure;
    bool finished_training = false;
    const std::string run_dir = dir + "/run";
    const auto cell_start = Clock::now();
    const std::string where = "cell " + std::to_string(i + 1) + "/" + std::to_string(total) + " " + cell.id;
    if (!cell.planner) {
      std::vector<std::string> argv = {o.dtd3,     "launch",          "--actors",  std::to_string(o.actors),
                                       "--config", cell.train.config, "--run-dir", run_dir};
      std::vector<std::string> sets = cell.train.settings;
      sets.insert(sets.end(), cell.settings.begin(), cell.settings.end());
      sets.push_back("agent.seed=" + std::to_string(cell.seed));
      sets.push_back("actor.seed=" + std::to_string(cell.seed * 1000));
      sets.push_back("transport.domain_id=" + std::to_string(CellDomain(o.out_dir, cell.id)));
      sets.push_back("transport.run_namespace=" + CellNamespace(o.out_dir, cell.id));
      for (const auto& s : sets) argv.insert(argv.end(), {"--set", s});
      const int64_t budget = cells[i].budget_updates;
      auto tick = [&] {
        const int64_t u = LatestLearnerUpdates(run_dir + "/metrics.jsonl");
        const double elapsed = std::chrono::duration<double>(Clock::now() - cell_start).count();
        double per_cell = trained > 0 ? training_s / trained : 0;
        if (per_cell == 0 && budget > 0 && u > 0)
          per_cell = elapsed * static_cast<double>(budget) / static_cast<double>(u);
        std::string line = "experiment: " + where + ": updates " + (u < 0 ? std::string("-") : std::to_string(u)) +
                           (budget > 0 ? " of " + std::to_string(budget) : "") + "; " + std::to_string(summary.done) +
                           " of " + std::to_string(total) + " cells done";
        if (per_cell > 0) line += ", about " + Duration(std::max(0.0, per_cell * training_left - elapsed)) + " left";
        o.progress(line);
      };
      // Interrupted after its budget was reached: nothing left to train.
      bool finished = was_done || (budget > 0 && CheckpointUpdates(run_dir + "/checkpoint") >= budget);
      for (int attempt = 1; attempt <= 2 && !finished && !o.stop_requested(); ++attempt) {
        const int rc = executor->Run(argv, dir + "/launch.log", tick);
        const int64_t done = CheckpointUpdates(run_dir + "/checkpoint");
        if (o.stop_requested()) break;
        if (rc == 0 && (budget == 0 || done >= budget)) {
          finished = true;
        } else {
          failure = "launch exited with status " + std::to_string(rc) + " at " + std::to_string(done) + " updates" +
                    (budget > 0 ? " of " + std::to_string(budget) : "") + " (see " + dir + "/launch.log)";
          o.progress("experiment: " + where + ": " + failure + (attempt == 1 ? "; retrying once" : ""));
        }
      }
      if (o.stop_requested()) {
        summary.interrupted = true;
        break;
      }
      if (finished && !was_done) {
        finished_training = true;
        failure.clear();
        training_s += std::chrono::duration<double>(Clock::now() - cell_start).count();
        ++trained;
        --training_left;
      }
    }
    for (size_t s = 0; failure.empty() && s < cell.eval_scenarios.size(); ++s) {
      const Scenario& scenario = cell.eval_scenarios[s];
      if (was_done && fs::exists(report(scenario))) continue;  // written by the finished cell
      std::vector<std::string> argv = EvalCommand(cell, scenario, o, dir, o.eval_episodes);
      argv.insert(argv.end(), {"--report", report(scenario)});
      int rc = -1;
      for (int attempt = 1; attempt <= 2 && rc != 0 && !o.stop_requested(); ++attempt) {
        rc = executor->Run(argv, dir + "/eval_" + scenario.name + ".log", {});
      }
      if (o.stop_requested()) break;
      if (rc != 0) failure = "eval on " + scenario.name + " exited with status " + std::to_string(rc) + " twice";
    }
    if (o.stop_requested()) {
      summary.interrupted = true;
      break;
    }
    if (!failure.empty()) {
      if (!cell.planner && !finished_training && !was_done) --training_left;  // not to be waited for in this run
      WriteFile(dir + "/failed", failure + "\n");
      summary.failed.push_back(cell.id + ": " + failure);
      o.progress("experiment: " + where + ": FAILED: " + failure);
      continue;
    }
    WriteFile(dir + "/done", "");
    ++summary.done;
    summary.reevaluated += was_done;
    o.progress("experiment: " + where + " done in " +
               Duration(std::chrono::duration<double>(Clock::now() - cell_start).count()) + "; " +
               std::to_string(summary.done) + " of " + std::to_string(total) + " cells done, " +
               Duration(std::chrono::duration<double>(Clock::now() - started).count()) + " so far");
  }
  return summary;
}

}  // namespace dtd3::app::experiment
