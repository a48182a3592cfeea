#include "app/role_common.h"

#include <unistd.h>

#include <filesystem>
#include <utility>

#include "common/util/logging.h"

namespace dtd3::app {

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

std::vector<std::string> ActorCommandLine(const std::string& dtd3_exe, bool full) {
  const std::filesystem::path lean = std::filesystem::path(dtd3_exe).parent_path() / "dtd3-actor";
  if (!full && access(lean.c_str(), X_OK) == 0) return {lean.string()};
  return {dtd3_exe, "actor"};
}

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

}  // namespace dtd3::app
