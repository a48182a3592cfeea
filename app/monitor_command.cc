// dtd3 monitor: a live table of every process of a run, from the status
// topic (the same counters the processes log): throughput, progress,
// policy lag, and "LOST" for a process silent for --lost-after status
// periods (app/monitor_table.h). Read-only; any number of monitors may watch
// one run. `--once --json` prints one JSON snapshot for scripts.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "app/command.h"
#include "app/monitor_table.h"
#include "common/dds/endpoints.h"
#include "common/dds/wire_checks.h"
#include "common/util/json_fields.h"
#include "common/util/shutdown.h"
#include "idl/dds/wirePubSubTypes.h"

namespace dtd3::app {
namespace {

using Clock = std::chrono::steady_clock;

struct MonitorArgs {
  ConfigOptions config;
  double period_s = 2.0;
  double duration_s = 0.0;  // 0 = until Ctrl-C
  int lost_after = 3;       // status periods
  bool once = false;
  bool json = false;
  double wait_s = 0;  // --once: 0 = 2.5 status periods, at least 2 s (discovery)
};

void PrintTable(const MonitorTable& table, Clock::time_point now) {
  std::printf("\n%-10s %-28s %-38s %-44s %-34s %s\n", "process", "identity", "throughput", "progress", "health",
              "lag");
  if (table.empty()) std::printf("(no process of this run seen yet)\n");
  for (const MonitorTable::Row& row : table.Rows(now)) {
    const std::string& j = row.last.json;
    const std::string& role = row.last.role;
    char name[32], who[96], a[64], b[96], c[96], lag[32] = "";
    std::snprintf(name, sizeof name, "%s-%u", role.c_str(), row.last.id);
    std::snprintf(who, sizeof who, "%s pid %u #%llu", row.last.host.c_str(), row.last.pid,
                  static_cast<unsigned long long>(row.last.incarnation % 100000));
    if (role == "actor") {
      std::snprintf(a, sizeof a, "%.0f env steps/s", util::JsonNumber(j, "env_steps_per_s"));
      std::snprintf(b, sizeof b, "%.0f steps, %.0f episodes, policy v%.0f", util::JsonNumber(j, "env_steps"),
                    util::JsonNumber(j, "episodes"), util::JsonNumber(j, "policy_version"));
      std::snprintf(c, sizeof c, "unsent %.0f, weights rejected %.0f", util::JsonNumber(j, "transitions_unsent"),
                    util::JsonNumber(j, "weights_rejected"));
      if (std::isfinite(row.policy_lag)) {
        std::snprintf(lag, sizeof lag, "%.0f versions", row.policy_lag);
      } else {
        std::snprintf(lag, sizeof lag, "?");
      }
    } else if (role == "replay") {
      std::snprintf(a, sizeof a, "%.0f inserts/s, %.0f samples/s", util::JsonNumber(j, "inserts_per_s"),
                    util::JsonNumber(j, "samples_per_s"));
      std::snprintf(b, sizeof b, "size %.0f, %.0f senders", util::JsonNumber(j, "size"),
                    util::JsonNumber(j, "senders"));
      std::snprintf(c, sizeof c, "rejected %.0f, gaps %.0f", util::JsonNumber(j, "rejected"),
                    util::JsonNumber(j, "gap_batches"));
    } else {
      std::snprintf(a, sizeof a, "%.1f updates/s, busy %.2f", util::JsonNumber(j, "updates_per_s"),
                    util::JsonNumber(j, "busy_fraction"));
      std::snprintf(b, sizeof b, "%.0f updates, weights v%.0f, success %.2f", util::JsonNumber(j, "updates"),
                    util::JsonNumber(j, "weights_version"), util::JsonNumber(j, "success_rate"));
      std::snprintf(c, sizeof c, "rejected batches %.0f, return %.1f", util::JsonNumber(j, "rejected_batches"),
                    util::JsonNumber(j, "episode_return"));
    }
    std::printf("%-10s %-28s %-38s %-44s %-34s %s", name, who, a, b, c, lag);
    if (row.lost) std::printf("  LOST (silent %.1f s)", row.age_s);
    std::printf("\n");
  }
  std::fflush(stdout);
}

int RunMonitor(const MonitorArgs& args) {
  const config::Config cfg = args.config.Load();
  util::InstallStopSignalHandlers();
  const double status_period_s = cfg.run().status_period_s();
  MonitorTable table(status_period_s, args.lost_after);
  dds::DdsContext dds(cfg.transport(), "monitor");
  dds::TypedReader<wire::Status, wire::StatusPubSubType> status(&dds, dds::topics::kStatus);
  if (!args.json) {
    std::printf("watching domain %d, namespace '%s' (%s)\n", cfg.transport().domain_id(),
                cfg.transport().run_namespace().c_str(), args.once ? "one snapshot" : "Ctrl-C to stop");
  }
  auto seconds = [](double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); };
  const auto start = Clock::now();
  const double once_wait_s = args.wait_s > 0 ? args.wait_s : std::max(2.5 * status_period_s, 2.0);
  const auto end = args.once ? start + seconds(once_wait_s)
                             : (args.duration_s > 0 ? start + seconds(args.duration_s) : Clock::time_point::max());
  auto next = start + seconds(args.period_s);
  auto show = [&] {
    if (args.json) {
      std::printf("%s\n", table.ToJson(Clock::now()).c_str());
      std::fflush(stdout);
    } else {
      PrintTable(table, Clock::now());
    }
  };
  while (!util::StopRequested() && Clock::now() < end) {
    status.Take(
        [&](wire::Status& s) {
          if (!dds::KnownStatusRole(s.role())) return;
          table.OnStatus({s.role(), s.id(), s.host(), s.pid(), s.incarnation(), s.seq_no(), s.json()}, Clock::now());
        },
        std::chrono::milliseconds(50));
    if (!args.once && Clock::now() >= next) {
      next = Clock::now() + seconds(args.period_s);
      show();
    }
  }
  if (args.once) {
    show();
    if (table.empty()) {
      std::fprintf(stderr, "dtd3 monitor: no status heard within %.1f s on domain %d, namespace '%s'\n", once_wait_s,
                   cfg.transport().domain_id(), cfg.transport().run_namespace().c_str());
      return kExitFailure;
    }
  }
  return kExitOk;
}

}  // namespace

Command AddMonitorCommand(CLI::App* parent) {
  auto args = std::make_shared<MonitorArgs>();
  CLI::App* app = parent->add_subcommand("monitor", "live table of every process of a run (from the status topic)");
  args->config.AddTo(app);
  app->add_option("--period", args->period_s, "seconds between tables")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app->add_option("--duration", args->duration_s, "stop after this many seconds (0 = until Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--lost-after", args->lost_after, "mark a process LOST after this many silent status periods")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app->add_flag("--once", args->once,
                "listen --wait seconds, print one snapshot and exit (status 1 if no process was heard)");
  app->add_option("--wait", args->wait_s, "with --once: seconds to listen (0 = 2.5 run.status_period_s, at least 2)")
      ->check(CLI::NonNegativeNumber);
  app->add_flag("--json", args->json,
                "print JSON instead of tables (every process with its last status, policy_lag and lost; see README, "
                "Metrics), one object per line");
  return {app, [args] { return RunMonitor(*args); }};
}

}  // namespace dtd3::app
