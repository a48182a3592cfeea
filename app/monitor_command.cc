// dtd3 monitor: a live table of every process of a run, from the status
// topic (the same counters the processes log). Read-only; any number of
// monitors may watch one run.
#include <chrono>
#include <cstdio>
#include <map>
#include <string>

#include "app/command.h"
#include "common/dds/endpoints.h"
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
};

struct Row {
  std::string json;
  Clock::time_point seen;
};

void PrintTable(const std::map<std::string, Row>& rows) {
  const auto now = Clock::now();
  std::printf("\n%-10s %-40s %-40s %s\n", "process", "throughput", "progress", "health");
  if (rows.empty()) std::printf("(no process of this run seen yet)\n");
  for (const auto& [name, row] : rows) {
    const std::string& j = row.json;
    char a[64], b[64], c[96];
    if (name.rfind("actor", 0) == 0) {
      std::snprintf(a, sizeof a, "%.0f env steps/s", util::JsonNumber(j, "env_steps_per_s"));
      std::snprintf(b, sizeof b, "%.0f steps, %.0f episodes, policy v%.0f", util::JsonNumber(j, "env_steps"),
                    util::JsonNumber(j, "episodes"), util::JsonNumber(j, "policy_version"));
      std::snprintf(c, sizeof c, "unsent %.0f, weights rejected %.0f", util::JsonNumber(j, "transitions_unsent"),
                    util::JsonNumber(j, "weights_rejected"));
    } else if (name.rfind("replay", 0) == 0) {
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
    const double age = std::chrono::duration<double>(now - row.seen).count();
    std::printf("%-10s %-40s %-40s %s%s\n", name.c_str(), a, b, c, age > 15 ? "  (silent: gone?)" : "");
  }
  std::fflush(stdout);
}

int RunMonitor(const MonitorArgs& args) {
  const config::Config cfg = args.config.Load();
  util::InstallStopSignalHandlers();
  dds::DdsContext dds(cfg.transport(), "monitor");
  dds::TypedReader<wire::Status, wire::StatusPubSubType> status(&dds, "status", dds::Channel::kStatus, 64);
  std::printf("watching domain %d, namespace '%s' (Ctrl-C to stop)\n", cfg.transport().domain_id(),
              cfg.transport().run_namespace().c_str());
  std::map<std::string, Row> rows;
  const auto start = Clock::now();
  auto next = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(args.period_s));
  while (!util::StopRequested()) {
    status.Take(
        [&](wire::Status& s) {
          if (s.role() != "actor" && s.role() != "replay" && s.role() != "learner") return;
          rows[s.role() + "-" + std::to_string(s.id())] = {s.json(), Clock::now()};
        },
        std::chrono::milliseconds(50));
    if (Clock::now() >= next) {
      next = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(args.period_s));
      PrintTable(rows);
    }
    if (args.duration_s > 0 && std::chrono::duration<double>(Clock::now() - start).count() >= args.duration_s) break;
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
  return {app, [args] { return RunMonitor(*args); }};
}

}  // namespace dtd3::app
