// dtd3 launch: one replay server, one learner and N actors as separate
// processes on this machine, watched over DDS, stopped on SIGINT/SIGTERM or
// when a budget of the configuration is reached.
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "app/command.h"
#include "app/supervisor.h"
#include "common/config/config.h"
#include "common/dds/endpoints.h"
#include "common/plot/run_plots.h"
#include "common/util/json_fields.h"
#include "common/util/logging.h"
#include "common/util/shutdown.h"
#include "idl/dds/wirePubSubTypes.h"

namespace dtd3::app {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

struct LaunchArgs {
  ConfigOptions config;
  int actors = 2;
  std::string run_dir;
};

std::string SelfExe() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this executable: " + ec.message());
  return p.string();
}

int RunLaunch(const LaunchArgs& args) {
  config::Config cfg = args.config.Load();
  if (args.actors < 1 || args.actors > 256) {
    throw BadInput{"--actors (" + std::to_string(args.actors) + ") must be in [1, 256]"};
  }
  if (!args.run_dir.empty()) cfg.mutable_run()->set_run_dir(args.run_dir);
  const std::filesystem::path run_dir = cfg.run().run_dir();
  std::filesystem::create_directories(run_dir);
  const std::string resolved = (run_dir / "config.textproto").string();
  {
    std::ofstream out(resolved, std::ios::trunc);
    out << "# Resolved configuration of this run (written by dtd3 launch).\n" << config::ToText(cfg);
    if (!out) throw std::runtime_error("cannot write " + resolved);
  }
  util::SetupLogging("launch", 0, run_dir.string());
  util::InstallStopSignalHandlers();
  // Every role runs its math on one thread unless configured otherwise.
  setenv("OPENBLAS_NUM_THREADS", "1", 0);

  dds::DdsContext dds(cfg.transport(), "launch");
  dds::TypedReader<wire::Status, wire::StatusPubSubType> status(&dds, "status", dds::Channel::kStatus, 64);

  const std::string exe = SelfExe();
  Supervisor sup;
  auto role_argv = [&](const std::string& role) { return std::vector<std::string>{exe, role, "--config", resolved}; };
  sup.Start("replay", true, role_argv("replay"));
  sup.Start("learner", true, role_argv("learner"));
  for (int i = 0; i < args.actors; ++i) {
    auto argv = role_argv("actor");
    argv.push_back("--actor-id");
    argv.push_back(std::to_string(i));
    sup.Start("actor-" + std::to_string(i), false, argv);
  }
  spdlog::info(
      "launch: replay, learner and {} actors started in {} (domain {}, namespace '{}'); budgets: "
      "{} env steps, {} updates, {} s",
      args.actors, run_dir.string(), cfg.transport().domain_id(), cfg.transport().run_namespace(),
      cfg.run().budget_env_steps(), cfg.run().budget_updates(), cfg.run().budget_seconds());

  // Every status of every process, one JSON line each: the run's metrics.
  std::ofstream metrics(run_dir / "metrics.jsonl", std::ios::app);
  std::map<uint32_t, double> actor_steps;
  double updates = 0;
  const auto start = Clock::now();
  const auto period = std::chrono::duration<double>(cfg.run().status_period_s());
  auto next_line = start + period;
  std::string reason = "signal";
  bool failed = false;
  // One status message of any process into metrics.jsonl and the counters.
  auto record = [&](wire::Status& s) {
    const bool known_role = s.role() == "actor" || s.role() == "learner" || s.role() == "replay";
    const std::string& j = s.json();
    if (!known_role || j.size() < 2 || j.front() != '{' || j.back() != '}' || j.find('\n') != std::string::npos) {
      return;  // not one of ours
    }
    metrics << "{\"time_ns\":" << s.time_ns() << ",\"role\":\"" << s.role() << "\",\"id\":" << s.id()
            << ",\"status\":" << j << "}\n";
    if (s.role() == "actor") actor_steps[s.id()] = util::JsonNumber(s.json(), "env_steps");
    if (s.role() == "learner") updates = util::JsonNumber(s.json(), "updates");
  };
  while (true) {
    status.Take(record, 50ms);
    for (int i : sup.Poll()) {
      const ChildProcess& c = sup.children()[i];
      spdlog::warn("launch: {} exited with status {}", c.name, c.exit_code);
      if (c.essential) {
        failed = true;
        reason = c.name + " exited";
      }
    }
    double env_steps = 0;
    for (const auto& [id, n] : actor_steps) env_steps += n;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (Clock::now() >= next_line) {
      next_line += period;
      spdlog::info("launch: {:.0f} s, env steps {:.0f} ({:.0f}/s), learner updates {:.0f}, actors reporting {}",
                   elapsed, env_steps, env_steps / elapsed, updates, actor_steps.size());
    }
    if (util::StopRequested()) break;
    if (failed) break;
    if (cfg.run().budget_env_steps() > 0 && env_steps >= cfg.run().budget_env_steps()) {
      reason = "env step budget reached";
      break;
    }
    if (cfg.run().budget_updates() > 0 && updates >= cfg.run().budget_updates()) {
      reason = "update budget reached";
      break;
    }
    if (cfg.run().budget_seconds() > 0 && elapsed >= cfg.run().budget_seconds()) {
      reason = "time budget reached";
      break;
    }
  }
  spdlog::info("launch: stopping ({})", reason);
  // Actors first (they stop producing), then the learner (it writes its
  // checkpoint), then the replay server.
  bool clean = sup.Stop("actor-", 10s);
  clean = sup.Stop("learner", 60s) && clean;
  clean = sup.Stop("replay", 10s) && clean;
  for (const ChildProcess& c : sup.children()) {
    if (c.exit_code != 0) failed = true;
    spdlog::info("launch: {} exit status {}", c.name, c.exit_code);
  }
  if (!clean) spdlog::error("launch: some processes had to be killed");
  // The final statuses the processes published while stopping (the
  // learner's last counters, the actors' final totals) belong to the run.
  while (status.Take(record, 200ms) > 0) {
  }
  // Training curves; a failure here is only a warning.
  metrics.close();
  try {
    const plot::RunPlots plots = plot::PlotRun(run_dir.string(), (run_dir / "plots").string());
    spdlog::info("launch: {} plots in {} ({})", plots.pngs.size(), (run_dir / "plots").string(), plot::Summary(plots));
  } catch (const std::exception& e) {
    spdlog::warn("launch: no plots: {}", e.what());
  }
  return failed || !clean ? kExitFailure : kExitOk;
}

}  // namespace

Command AddLaunchCommand(CLI::App* parent) {
  auto args = std::make_shared<LaunchArgs>();
  CLI::App* app =
      parent->add_subcommand("launch", "start a local cluster: 1 replay + 1 learner + N actors, as processes");
  args->config.AddTo(app);
  app->add_option("--actors", args->actors, "number of actor processes")->capture_default_str();
  app->add_option("--run-dir", args->run_dir, "run directory (default: run.run_dir)");
  return {app, [args] { return RunLaunch(*args); }};
}

}  // namespace dtd3::app
