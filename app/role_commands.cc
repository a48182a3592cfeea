// dtd3 replay | learner: one role per process (the actor: actor_command.cc).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "app/command.h"
#include "app/role_common.h"
#include "common/config/config.h"
#include "common/policy/state_dim.h"
#include "common/util/logging.h"
#include "common/util/shutdown.h"
#include "learner/learner_service.h"
#include "replay_server/replay_service.h"

namespace dtd3::app {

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

}  // namespace dtd3::app
