// dtd3 experiment: the paper's Table I or II as cells of real training runs
// and evaluations, resumable (docs/EXPERIMENTS.md; app/experiment/).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>

#include "app/command.h"
#include "app/experiment/curves.h"
#include "app/experiment/pictures.h"
#include "app/experiment/plan.h"
#include "app/experiment/runner.h"
#include "app/experiment/tables.h"
#include "common/config/config.h"
#include "common/util/shutdown.h"

namespace dtd3::app {
namespace {

namespace ex = experiment;

struct ExperimentArgs {
  ex::Spec spec;
  std::string out;
  std::string train_on = "per-scenario";
  std::string paper_dir = "docs/paper";
  int actors = 2;
  bool dry_run = false;
  int picture_episodes = 3;
};

std::string SelfPath() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this executable: " + ec.message());
  return p.string();
}

std::string Join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

void WriteText(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!(out << text) || !out.flush()) throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

config::Config LoadOrBadInput(const std::string& path, const std::vector<std::string>& sets, const std::string& what) {
  try {
    return config::LoadConfig(path, sets);
  } catch (const config::ConfigError& e) {
    throw BadInput{what + ": " + e.what()};
  }
}

std::string CommandLine(const ExperimentArgs& a) {
  const ex::Spec& s = a.spec;
  std::string c = "dtd3 experiment --table " + std::to_string(s.table) + " --seeds " + std::to_string(s.seeds) +
                  " --out " + a.out + " --train-on " + a.train_on;
  if (!s.agents.empty()) c += " --agents " + Join(s.agents, ",");
  if (!s.scenarios.empty()) c += " --scenarios " + Join(s.scenarios, ",");
  if (!s.planners.empty()) c += " --planners " + Join(s.planners, ",");
  if (s.budget_updates > 0) c += " --budget-updates " + std::to_string(s.budget_updates);
  if (s.budget_seconds > 0) c += " --budget-seconds " + std::to_string(s.budget_seconds);
  c += " --episodes " + std::to_string(s.eval_episodes) + " --seed " + std::to_string(s.eval_seed);
  if (a.actors != 2) c += " --actors " + std::to_string(a.actors);
  for (const auto& o : s.overrides) c += " --set " + o;
  return c;
}

int RunExperiment(ExperimentArgs args) {
  args.spec.train_on = args.train_on;  // checked by BuildCells
  if (args.actors < 1) throw BadInput{"--actors: " + std::to_string(args.actors) + " must be >= 1"};
  const std::vector<ex::Cell> cells = ex::BuildCells(args.spec);  // std::invalid_argument -> exit 2

  // Every cell's configuration loads before anything runs, and gives the
  // update budget that tells a finished run from an interrupted one.
  std::vector<ex::PlannedCell> planned;
  std::map<std::string, double> cost_limits;
  for (const auto& cell : cells) {
    ex::PlannedCell p{cell, 0};
    if (!cell.planner) {
      std::vector<std::string> sets = cell.train.settings;
      sets.insert(sets.end(), cell.settings.begin(), cell.settings.end());
      p.budget_updates = LoadOrBadInput(cell.train.config, sets, "cell " + cell.id).run().budget_updates();
    }
    for (const auto& s : cell.eval_scenarios) {
      std::vector<std::string> sets = s.settings;
      for (const auto& set : cell.settings) {
        if (set.rfind("run.", 0) != 0) sets.push_back(set);
      }
      cost_limits[s.name] = LoadOrBadInput(s.config, sets, "cell " + cell.id + ", evaluation on " + s.name)
                                .agent()
                                .lagrange()
                                .cost_limit();
    }
    planned.push_back(std::move(p));
  }
  if (args.dry_run) {
    for (const auto& p : planned) {
      // Of a finished cell: the scenarios the plan added since.
      const std::vector<std::string> missing = ex::MissingReports(args.out, p.cell);
      std::string state;
      if (ex::CellDone(args.out, p.cell.id)) {
        state = missing.empty() ? " (done)" : " (trained; to evaluate on " + Join(missing, ", ") + ")";
      }
      std::printf("%s%s", p.cell.id.c_str(), state.c_str());
      if (!p.cell.planner) {
        std::vector<std::string> sets = p.cell.train.settings;
        sets.insert(sets.end(), p.cell.settings.begin(), p.cell.settings.end());
        std::printf(": %s --set %s", p.cell.train.config.c_str(), Join(sets, " --set ").c_str());
      }
      std::printf("\n");
    }
    std::printf("%zu cells; every configuration is valid\n", planned.size());
    return kExitOk;
  }
  std::filesystem::create_directories(args.out);
  util::InstallStopSignalHandlers();

  const bool tty = isatty(STDERR_FILENO) != 0;
  auto last_line = std::chrono::steady_clock::now() - std::chrono::hours(1);
  ex::RunnerOptions o;
  o.dtd3 = SelfPath();
  o.out_dir = args.out;
  o.actors = args.actors;
  o.eval_episodes = args.spec.eval_episodes;
  o.eval_seed = args.spec.eval_seed;
  o.stop_requested = [] { return util::StopRequested(); };
  o.progress = [&](const std::string& line) {
    const bool live = line.find(" left") != std::string::npos || line.find(": updates ") != std::string::npos;
    if (live && tty) {
      std::fprintf(stderr, "\r\033[K%s", line.c_str());
    } else if (!live || std::chrono::steady_clock::now() - last_line >= std::chrono::seconds(30)) {
      std::fprintf(stderr, "%s%s\n", tty ? "\r\033[K" : "", line.c_str());
      last_line = std::chrono::steady_clock::now();
    }
    std::fflush(stderr);
  };
  std::fprintf(stderr, "experiment: %zu cells into %s\n", planned.size(), args.out.c_str());
  ex::ProcessExecutor executor(o.stop_requested);
  const ex::RunSummary summary = ex::RunCells(planned, o, &executor);

  const auto rows = ex::CollectRows(planned, args.out, cost_limits);
  const std::string header = "# Table " + std::to_string(args.spec.table) + " (" + args.train_on +
                             " training)\n\nMade by `" + CommandLine(args) + "`: " + std::to_string(summary.done) +
                             " of " + std::to_string(planned.size()) + " cells finished. Success over " +
                             std::to_string(args.spec.eval_episodes) + " episodes of `--seed " +
                             std::to_string(args.spec.eval_seed) +
                             "` per cell; mean, sample sd and range over the seeds, the pooled 95 % Wilson interval.";
  const ex::TableText t =
      ex::RenderTables(args.spec.table, rows, ex::PaperSuccess(args.spec.table, args.paper_dir), header);
  const std::string stem = args.out + "/table" + std::to_string(args.spec.table);
  WriteText(args.out + "/cells.csv", t.cells_csv);
  WriteText(stem + ".csv", t.table_csv);
  WriteText(stem + ".md", t.markdown);
  const std::vector<std::string> curves = ex::WriteCurves(planned, args.out);
  std::vector<std::string> picture_failures;
  std::vector<std::string> pictures;
  if (!summary.interrupted) {
    pictures = ex::WritePictures(planned, o, &executor, args.picture_episodes, &picture_failures);
    for (const auto& f : picture_failures) std::fprintf(stderr, "experiment: %s\n", f.c_str());
  }
  std::fprintf(
      stderr,
      "experiment: %d of %zu cells done (%d finished before, %d of those evaluated again), %zu failed; tables in "
      "%s.md and .csv, %zu learning curve chart(s) and %zu episode montage(s) in %s\n",
      summary.done, planned.size(), summary.skipped + summary.reevaluated, summary.reevaluated, summary.failed.size(),
      stem.c_str(), curves.size(), pictures.size(), args.out.c_str());
  for (const auto& f : summary.failed) std::fprintf(stderr, "experiment: failed: %s\n", f.c_str());
  if (summary.interrupted) {
    std::fprintf(stderr, "experiment: interrupted; the same command resumes it\n");
    return kExitFailure;
  }
  return summary.failed.empty() ? kExitOk : kExitFailure;
}

}  // namespace

Command AddExperimentCommand(CLI::App* parent) {
  auto args = std::make_shared<ExperimentArgs>();
  CLI::App* app = parent->add_subcommand(
      "experiment",
      "the paper's Table I (agents and planners x scenarios) or II (ablation rows A-F) as real training runs and "
      "evaluations, resumable: rerunning the command skips finished cells (docs/EXPERIMENTS.md)");
  app->add_option("--table", args->spec.table, "1 or 2")->required();
  app->add_option("--out", args->out, "output directory (cells/, cells.csv, table<N>.md, table<N>.csv)")->required();
  app->add_option("--seeds", args->spec.seeds, "training seeds per row: 1..N")->capture_default_str();
  app->add_option("--agents", args->spec.agents,
                  "Table I rows: ddpg, sac, td3, itd3, td3_ee, dynamic_td3 (default all)")
      ->delimiter(',');
  app->add_option("--scenarios", args->spec.scenarios,
                  "evaluation scenarios: s1d1, s3d2, s3d3, s3d4, s3d5, s3d5_noisy (default: Table I the five, "
                  "Table II s3d5 and s3d5_noisy)")
      ->delimiter(',');
  app->add_option("--planners", args->spec.planners, "planner rows (both tables): apf, mpc, or none (default apf,mpc)")
      ->delimiter(',');
  app->add_option("--budget-updates", args->spec.budget_updates, "updates per training run (default: the config's)");
  app->add_option("--budget-seconds", args->spec.budget_seconds, "seconds per training run instead");
  app->add_option("--picture-episodes", args->picture_episodes,
                  "draw the first N evaluation episodes of every row side by side per scenario "
                  "(OUT/episodes_<scenario>_<e>.png; 0 = none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app->add_option(
         "--train-on", args->train_on,
         "per-scenario (one run per scenario, evaluated there), mixture, or a scenario name "
         "(one run per row and seed trained on it, evaluated on every scenario; Table II: s3d5 as in the paper)")
      ->capture_default_str();
  app->add_option("--episodes", args->spec.eval_episodes, "evaluation episodes per cell and scenario")
      ->capture_default_str();
  app->add_option("--seed", args->spec.eval_seed, "evaluation seed (the same episodes for every row)")
      ->capture_default_str();
  app->add_option("--actors", args->actors, "actor processes per training run")->capture_default_str();
  app->add_option("--config-dir", args->spec.config_dir, "where the scenarios' .textproto files are")
      ->capture_default_str();
  app->add_option("--paper-dir", args->paper_dir, "the paper's numbers (paper_results.csv, paper_ablation.csv)")
      ->capture_default_str();
  app->add_flag("--dry-run", args->dry_run, "list the cells (and which are done), validate their configs, run nothing");
  app->add_option("--set", args->spec.overrides, "override one field in every training run (repeatable)")
      ->type_name("PATH=VALUE");
  return {app, [args] { return RunExperiment(*args); }};
}

}  // namespace dtd3::app
