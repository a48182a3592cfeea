// dtd3 launch: one replay server, one learner and N actors as separate
// processes on this machine, watched over DDS, stopped on SIGINT/SIGTERM or
// when a budget of the configuration is reached. A role process that dies
// is started again with back-off (RestartPolicy) unless --restart-failed is
// off; the run fails only when a process's restarts are exhausted.
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <thread>
#include <utility>

#include "app/command.h"
#include "app/restart_policy.h"
#include "app/role_common.h"
#include "app/supervisor.h"
#include "common/config/config.h"
#include "common/dds/endpoints.h"
#include "common/dds/shm_sweep.h"
#include "common/dds/weights_signature.h"
#include "common/dds/wire_checks.h"
#include "common/metrics/jsonl_file.h"
#include "common/plot/run_plots.h"
#include "common/util/json_fields.h"
#include "common/util/logging.h"
#include "common/util/process_identity.h"
#include "common/util/shutdown.h"
#include "idl/dds/wirePubSubTypes.h"
#include "learner/checkpoint.h"

namespace dtd3::app {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// Removes the Fast DDS segments of dead processes created since `since`
// (common/dds/shm_sweep.h).
void SweepShm(std::chrono::system_clock::time_point since) {
  const int n = dds::RemoveDeadShmSegments("/dev/shm", std::chrono::seconds(10), since);
  if (n > 0) spdlog::info("launch: removed {} shared-memory segment(s) of dead processes from /dev/shm", n);
}

struct LaunchArgs {
  ConfigOptions config;
  int actors = 2;
  std::string run_dir;
  bool restart_failed = true;
  RestartOptions restart;
  int metrics_port_base = 0;  // 0 = off; else replay P, learner P+1, actor i P+2+i
  std::string metrics_address = "0.0.0.0";
  bool full_actors = false;  // `dtd3 actor` (LibTorch) even when dtd3-actor is there
  bool pin_learner = false;  // the learner alone on one CPU, every other role on the rest
};

// What launch does with each of its role processes beyond starting it.
struct Watched {
  RestartPolicy policy;
  std::optional<Clock::time_point> restart_at;  // a restart is due then
  bool exhausted = false;                       // died with no restart left
};

std::string SelfExe() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this executable: " + ec.message());
  return p.string();
}

// Whether the run's checkpoint records at least `budget` (> 0) updates.
bool LearnerReachedBudget(const std::string& run_dir, int64_t budget) {
  if (budget <= 0) return false;
  const util::StatusOr<std::string> dir = learner::ResolveCheckpointDir(run_dir + "/checkpoint");
  if (!dir.ok()) return false;  // no checkpoint: not finished
  const util::StatusOr<learner::CheckpointManifest> manifest = learner::ReadManifest(*dir);
  return manifest.ok() && manifest->updates >= budget;  // an unreadable one: not finished
}

int RunLaunch(const LaunchArgs& args) {
  config::Config cfg = args.config.Load();
  if (args.actors < 1 || args.actors > 256) {
    throw BadInput{"--actors (" + std::to_string(args.actors) + ") must be in [1, 256]"};
  }
  if (const util::Status problem = ValidateRestartOptions(args.restart); !problem.ok()) throw BadInput{problem.message()};
  if (args.metrics_port_base != 0 && args.metrics_port_base + 1 + args.actors > 65535) {
    throw BadInput{"--metrics-port-base (" + std::to_string(args.metrics_port_base) + ") + 1 + --actors (" +
                   std::to_string(args.actors) + ") must be <= 65535"};
  }
  if (!args.run_dir.empty()) cfg.mutable_run()->set_run_dir(args.run_dir);
  const std::filesystem::path run_dir = cfg.run().run_dir();
  std::filesystem::create_directories(run_dir);
  // Signed weights (docs/SECURITY.md): the run's key, made once and kept
  // with the run, so a resumed run and its restarted roles sign alike.
  if (cfg.transport().weights_key_file().empty()) {
    const std::filesystem::path key = std::filesystem::absolute(run_dir / "weights.key");
    if (!std::filesystem::exists(key)) dds::WeightsKey::Create(key.string());
    cfg.mutable_transport()->set_weights_key_file(key.string());
  }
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
  // Created before any role starts, so it matches every status writer.
  dds::TypedReader<wire::Status, wire::StatusPubSubType> status(&dds, dds::topics::kStatus);

  const std::string exe = SelfExe();
  // Shared-memory segments created from now on are this run's (SweepShm at the end).
  const auto launch_started = std::chrono::system_clock::now();
  Supervisor sup;
  // `offset`: the role's place in the --metrics-port-base block.
  auto role_argv = [&](const std::string& role, int offset) {
    std::vector<std::string> argv{exe, role, "--config", resolved};
    if (args.metrics_port_base != 0) {
      argv.insert(argv.end(), {"--metrics-port", std::to_string(args.metrics_port_base + offset), "--metrics-address",
                               args.metrics_address});
    }
    return argv;
  };
  // --pin-learner: the learner gets the last of launch's CPUs to itself, the
  // replay server and the actors share the others (docs/BENCHMARKS.md,
  // "Learner in a run").
  std::vector<int> learner_cpus, other_cpus;
  if (args.pin_learner) {
    other_cpus = AllowedCpus();
    if (other_cpus.size() >= 2) {
      learner_cpus = {other_cpus.back()};
      other_cpus.pop_back();
      spdlog::info("launch: the learner runs on CPU {}, the other roles on the other {} CPU(s)", learner_cpus[0],
                   other_cpus.size());
    } else {
      spdlog::warn("launch: --pin-learner needs 2 CPUs or more; launch may run on {}: not pinned", other_cpus.size());
      other_cpus.clear();
    }
  }
  sup.Start("replay", true, role_argv("replay", 0), other_cpus);
  sup.Start("learner", true, role_argv("learner", 1), learner_cpus);
  // The lean dtd3-actor beside this executable, unless --full-actors.
  const std::vector<std::string> actor_exe = ActorCommandLine(exe, args.full_actors);
  spdlog::info("launch: actors run {}",
               actor_exe.size() == 1 ? actor_exe[0] + " (lean, no LibTorch)" : exe + " actor (LibTorch)");
  for (int i = 0; i < args.actors; ++i) {
    std::vector<std::string> argv = role_argv("actor", 2 + i);
    argv.erase(argv.begin(), argv.begin() + 2);
    argv.insert(argv.begin(), actor_exe.begin(), actor_exe.end());
    argv.push_back("--actor-id");
    argv.push_back(std::to_string(i));
    sup.Start("actor-" + std::to_string(i), false, argv, other_cpus);
  }
  std::vector<Watched> watched(sup.children().size(), Watched{RestartPolicy(args.restart), std::nullopt, false});
  spdlog::info(
      "launch (host {} pid {}): replay, learner and {} actors started in {} (domain {}, namespace '{}'); budgets: "
      "{} env steps, {} updates, {} s; restarts: {}",
      util::HostName(), util::ProcessId(), args.actors, run_dir.string(), cfg.transport().domain_id(),
      cfg.transport().run_namespace(), cfg.run().budget_env_steps(), cfg.run().budget_updates(),
      cfg.run().budget_seconds(),
      args.restart_failed
          ? fmt::format("up to {} per process within {} s, back-off {} s doubling to {} s", args.restart.max_restarts,
                        args.restart.window_s, args.restart.first_delay_s, args.restart.max_delay_s)
          : std::string("off (--restart-failed=false)"));
  for (const ChildProcess& c : sup.children()) spdlog::info("launch: {} is pid {}", c.name, c.pid);

  // Every status of every process, one JSON line each: the run's metrics.
  // A line that cannot be written (a full disk) is lost alone and counted;
  // the next is tried as usual (common/metrics/jsonl_file.h).
  dtd3::metrics::JsonlFile metrics((run_dir / "metrics.jsonl").string());
  util::RateLimitedLog metrics_log(10.0);
  bool metrics_failing = false;
  // Latest env steps per actor process (id, incarnation): a restarted
  // actor counts from 0 again, and its earlier life's steps still count.
  std::map<std::pair<uint32_t, uint64_t>, double> actor_steps;
  double updates = 0;
  const auto start = Clock::now();
  const auto period = std::chrono::duration<double>(cfg.run().status_period_s());
  auto next_line = start + period;
  std::string reason = "signal";
  bool failed = false;
  bool learner_finished = false;  // it exited 0 with the update budget in its checkpoint
  // One status message of any process into metrics.jsonl and the counters.
  auto record = [&](wire::Status& s) {
    if (!dds::StatusIsOurs(s)) return;  // not one of ours
    if (!metrics.Append(dds::StatusMetricsLine(s))) {
      metrics_failing = true;
      uint64_t suppressed = 0;
      if (metrics_log.ShouldLog(&suppressed)) {
        spdlog::warn("launch: a status line could not be written to metrics.jsonl ({}); {} lost so far",
                     metrics.last_error(), metrics.dropped());
      }
    } else if (metrics_failing) {
      metrics_failing = false;
      spdlog::info("launch: metrics.jsonl is written again; {} status lines were lost meanwhile", metrics.dropped());
    }
    if (s.role() == "actor") actor_steps[{s.id(), s.incarnation()}] = util::JsonNumber(s.json(), "env_steps");
    if (s.role() == "learner") updates = util::JsonNumber(s.json(), "updates");
  };
  while (true) {
    status.Take(record, 50ms);
    for (int i : sup.Poll()) {
      const ChildProcess& c = sup.children()[i];
      Watched& w = watched[i];
      const bool finished = c.exit_code == 0 && c.term_signal == 0;
      if (finished || !args.restart_failed) {
        // A clean exit nobody asked for is not a crash: never restarted.
        if (finished && c.name == "learner" && LearnerReachedBudget(run_dir.string(), cfg.run().budget_updates())) {
          // Its checkpoint holds the update budget: it finished, maybe before
          // its last status reached us.
          spdlog::info("launch: the learner finished its {} updates (pid {} exited with status 0)",
                       cfg.run().budget_updates(), c.pid);
          learner_finished = true;
          continue;
        }
        spdlog::warn("launch: {} (pid {}) {}; not restarted ({})", c.name, c.pid, DescribeExit(c),
                     finished ? "it finished" : "--restart-failed=false");
        if (c.essential) {
          failed = true;
          reason = c.name + " exited";
        }
        continue;
      }
      const RestartPolicy::Decision d = w.policy.OnDeath(Clock::now());
      if (d.restart) {
        spdlog::warn("launch: {} (pid {}) {}; restart {}/{} in {} s", c.name, c.pid, DescribeExit(c), d.attempt,
                     d.max_restarts, d.delay_s);
        w.restart_at =
            Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(d.delay_s));
        continue;
      }
      w.exhausted = true;
      spdlog::error(
          "launch: {} (pid {}) {}; restarts exhausted ({} deaths within {} s, --max-restarts {}): it stays down",
          c.name, c.pid, DescribeExit(c), d.attempt, args.restart.window_s, d.max_restarts);
      if (c.essential) {
        failed = true;
        reason = c.name + " died and its restarts are exhausted";
      }
    }
    for (size_t i = 0; i < watched.size(); ++i) {
      Watched& w = watched[i];
      if (!w.restart_at || Clock::now() < *w.restart_at || util::StopRequested()) continue;
      w.restart_at.reset();
      sup.Restart(static_cast<int>(i));
      const ChildProcess& c = sup.children()[i];
      spdlog::info("launch: {} restarted as pid {} (start {})", c.name, c.pid, c.starts);
    }
    {
      // No actor left and none coming back: the run cannot go on.
      bool any_actor = false;
      for (size_t i = 0; i < watched.size(); ++i) {
        const ChildProcess& c = sup.children()[i];
        if (c.name.rfind("actor-", 0) == 0 && (c.running || watched[i].restart_at)) any_actor = true;
      }
      if (!any_actor && !failed) {
        failed = true;
        reason = "no actor left running";
      }
    }
    double env_steps = 0;
    std::set<uint32_t> actor_ids;
    for (const auto& [process, n] : actor_steps) {
      env_steps += n;
      actor_ids.insert(process.first);
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (Clock::now() >= next_line) {
      next_line += period;
      spdlog::info("launch: {:.0f} s, env steps {:.0f} ({:.0f}/s), learner updates {:.0f}, actors reporting {}",
                   elapsed, env_steps, env_steps / elapsed, updates, actor_ids.size());
    }
    if (util::StopRequested()) break;
    if (failed) break;
    if (cfg.run().budget_env_steps() > 0 && env_steps >= cfg.run().budget_env_steps()) {
      reason = "env step budget reached";
      break;
    }
    if (cfg.run().budget_updates() > 0 && (updates >= cfg.run().budget_updates() || learner_finished)) {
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
  // Statuses keep being recorded while they stop (every one belongs in
  // metrics.jsonl, and the reader's history is bounded).
  const auto drain = [&] { status.Take(record, 20ms); };
  for (Watched& w : watched) w.restart_at.reset();  // a pending restart is moot now
  bool clean = sup.Stop("actor-", 10s, drain);
  clean = sup.Stop("learner", 60s, drain) && clean;
  clean = sup.Stop("replay", 10s, drain) && clean;
  int restarts = 0;
  for (size_t i = 0; i < watched.size(); ++i) {
    const ChildProcess& c = sup.children()[i];
    restarts += c.starts - 1;
    // A process that died and was restarted counts by its last life; one
    // whose restart was still due when the run stopped did not fail.
    const bool awaiting_restart =
        !c.stop_requested && !watched[i].exhausted && args.restart_failed && !(c.exit_code == 0 && c.term_signal == 0);
    // Our own SIGTERM can land before a process has installed its handler
    // (it was still starting): stopped as asked, not a failure.
    const bool stopped_while_starting = c.stop_requested && c.term_signal == SIGTERM;
    if (stopped_while_starting) spdlog::info("launch: {} was stopped while it was starting", c.name);
    if (watched[i].exhausted || (c.exit_code != 0 && !awaiting_restart && !stopped_while_starting)) failed = true;
    spdlog::info("launch: {} exit status {} ({} start{})", c.name, c.exit_code, c.starts, c.starts == 1 ? "" : "s");
  }
  spdlog::info("launch: {} restart{} in this run", restarts, restarts == 1 ? "" : "s");
  if (!clean) spdlog::error("launch: some processes had to be killed");
  // The final statuses the processes published while stopping (the
  // learner's last counters, the actors' final totals) belong to the run.
  while (status.Take(record, 200ms) > 0) {
  }
  // Every role has stopped: remove what the killed ones left (segments
  // created since this launch started; not while its roles run, whose
  // transports may still refer to a dead peer's segment).
  SweepShm(launch_started);
  if (metrics.dropped() > 0) {
    spdlog::warn("launch: {} status lines could not be written to metrics.jsonl (last: {})", metrics.dropped(),
                 metrics.last_error());
  }
  // Training curves; a failure here is only a warning.
  try {
    const plot::RunPlots plots = plot::PlotRun(run_dir.string(), (run_dir / "plots").string());
    spdlog::info("launch: {} plots in {} ({})", plots.pngs.size(), (run_dir / "plots").string(), plot::Summary(plots));
  } catch (const std::exception& e) {
    spdlog::warn("launch: no plots: {}", e.what());
  }
  if (failed) spdlog::error("launch: run failed ({})", reason);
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
  app->add_flag(
      "--restart-failed,!--no-restart-failed", args->restart_failed,
      "on by default: start a role process again when it dies (a signal or a non-zero exit), with back-off; the run "
      "fails only when a process's restarts are exhausted. --restart-failed=false: a dead actor stays "
      "down and fails the run at its end, a dead learner or replay server stops the run at once");
  app->add_option("--max-restarts", args->restart.max_restarts,
                  "restarts allowed per process within --restart-window-s; one more death exhausts them")
      ->capture_default_str();
  app->add_option("--restart-window-s", args->restart.window_s, "restarts older than this are forgotten")
      ->capture_default_str();
  app->add_option("--restart-delay-s", args->restart.first_delay_s,
                  "back-off before the first restart in a window; it doubles with each further one")
      ->capture_default_str();
  app->add_option("--restart-max-delay-s", args->restart.max_delay_s, "cap of the back-off")->capture_default_str();
  app->add_option("--metrics-port-base", args->metrics_port_base,
                  "Prometheus /metrics ports: replay on P, learner on P+1, actor i on P+2+i (0 = off)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  app->add_option("--metrics-address", args->metrics_address, "address the roles' metrics ports bind")
      ->capture_default_str();
  app->add_flag("--full-actors", args->full_actors,
                "run the actors as `dtd3 actor` (with LibTorch) even when the lean dtd3-actor is next to dtd3");
  app->add_flag("--pin-learner", args->pin_learner,
                "run the learner alone on one CPU (the last launch may use) and the other roles on the rest "
                "(needs 2 CPUs or more)");
  return {app, [args] { return RunLaunch(*args); }};
}

}  // namespace dtd3::app
