// dtd3 replay | learner | actor: one role per process.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "actor/actor_service.h"
#include "app/command.h"
#include "common/config/config.h"
#include "common/metrics/exposition.h"
#include "common/metrics/metrics_server.h"
#include "common/nn/policy.h"
#include "common/policy/state_dim.h"
#include "common/util/logging.h"
#include "common/util/shutdown.h"
#include "learner/learner_service.h"
#include "replay_server/replay_service.h"

namespace dtd3::app {
namespace {

struct RoleArgs {
  ConfigOptions config;
  std::string run_dir;  // overrides run.run_dir
  int id = 0;
  int64_t max_env_steps = 0;
  int metrics_port = 0;  // 0 = off
  std::string metrics_address = "0.0.0.0";
};

config::Config LoadRoleConfig(const RoleArgs& args) {
  config::Config c = args.config.Load();
  if (!args.run_dir.empty()) c.mutable_run()->set_run_dir(args.run_dir);
  return c;
}

void AddRoleOptions(CLI::App* app, RoleArgs* args) {
  args->config.AddTo(app);
  app->add_option("--run-dir", args->run_dir, "run directory for logs and checkpoints (default: run.run_dir)");
  app->add_option("--metrics-port", args->metrics_port,
                  "serve Prometheus metrics on http://ADDRESS:PORT/metrics (0 = off)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  app->add_option("--metrics-address", args->metrics_address, "address --metrics-port binds")->capture_default_str();
}

// The role's /metrics, or null when --metrics-port is 0. Started before the
// role's DDS endpoints so a taken port fails at once (BadInput: exit 2).
// Declared after `registry` by the caller, so it stops before it.
std::unique_ptr<metrics::MetricsServer> StartMetrics(const RoleArgs& args, const metrics::Registry* registry) {
  if (args.metrics_port == 0) return nullptr;
  util::StatusOr<std::unique_ptr<metrics::MetricsServer>> server =
      metrics::MetricsServer::Start(args.metrics_address, args.metrics_port, [registry] { return registry->Render(); });
  if (!server.ok()) {
    throw BadInput{"--metrics-port (" + std::to_string(args.metrics_port) + "): " + server.status().message()};
  }
  spdlog::info("metrics on http://{}:{}/metrics", args.metrics_address, (*server)->port());
  return std::move(server).value();
}

// Threads on purpose: one intra-op thread per role unless configured (two
// cores shared by every process of a local cluster).
void SetThreads(int n) {
  setenv("OPENBLAS_NUM_THREADS", std::to_string(n).c_str(), 0);
  nn::SetTorchThreads(n);
}

// A role that stopped to be started again (util::RequestRestart) exits
// with kExitRestart, whatever its service returned.
int ExitStatus(int service_status) { return util::RestartRequested() ? kExitRestart : service_status; }

}  // namespace

Command AddReplayCommand(CLI::App* parent) {
  auto args = std::make_shared<RoleArgs>();
  CLI::App* app = parent->add_subcommand("replay", "run the replay server (one per run)");
  AddRoleOptions(app, args.get());
  auto options = std::make_shared<replay::ReplayServiceOptions>();
  app->add_flag("--ignore-bad-snapshot", options->ignore_bad_snapshot,
                "start empty when the replay snapshot cannot be restored (it is set aside as replay.snapshot.refused) "
                "instead of exiting with status 2");
  return {app, [args, options] {
            const config::Config c = LoadRoleConfig(*args);
            util::SetupLogging("replay", 0, c.run().run_dir());
            metrics::Registry registry;
            const auto server = StartMetrics(*args, &registry);
            util::InstallStopSignalHandlers();
            return ExitStatus(replay::RunReplayService(c, policy::TransitionLayoutFor(c), *options, &registry));
          }};
}

Command AddLearnerCommand(CLI::App* parent) {
  auto args = std::make_shared<RoleArgs>();
  CLI::App* app = parent->add_subcommand("learner", "run the learner (one per run); broadcasts weights");
  AddRoleOptions(app, args.get());
  return {app, [args] {
            const config::Config c = LoadRoleConfig(*args);
            util::SetupLogging("learner", 0, c.run().run_dir());
            metrics::Registry registry;
            const auto server = StartMetrics(*args, &registry);
            util::InstallStopSignalHandlers();
            SetThreads(c.learner().torch_threads());
            return ExitStatus(learner::RunLearnerService(c, 0, &registry));
          }};
}

Command AddActorCommand(CLI::App* parent) {
  auto args = std::make_shared<RoleArgs>();
  CLI::App* app = parent->add_subcommand("actor", "run one actor (K environment copies); start as many as you like");
  AddRoleOptions(app, args.get());
  app->add_option("--actor-id", args->id, "this actor's id, unique in the run")->check(CLI::Range(0, 1 << 20));
  app->add_option("--max-env-steps", args->max_env_steps, "stop after this many env steps (0 = until stopped)")
      ->check(CLI::NonNegativeNumber);
  return {app, [args] {
            const config::Config c = LoadRoleConfig(*args);
            util::SetupLogging("actor", args->id, c.run().run_dir());
            metrics::Registry registry;
            const auto server = StartMetrics(*args, &registry);
            util::InstallStopSignalHandlers();
            SetThreads(c.actor().torch_threads());
            return ExitStatus(actor::RunActorService(c, args->id, args->max_env_steps, &registry));
          }};
}

}  // namespace dtd3::app
