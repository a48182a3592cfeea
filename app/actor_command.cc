// `dtd3 actor` and the lean `dtd3-actor` executable (app/actor_main.cc):
// one actor process, K environment copies.
#include "actor/actor_service.h"
#include "app/role_common.h"
#include "common/util/logging.h"

namespace dtd3::app {

Command AddActorOptions(CLI::App* app) {
  auto args = std::make_shared<RoleArgs>();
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

Command AddActorCommand(CLI::App* parent) {
  return AddActorOptions(
      parent->add_subcommand("actor", "run one actor (K environment copies); start as many as you like"));
}

}  // namespace dtd3::app
