// dtd3: one executable, one subcommand per role.
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/cli_main.h"
#include "app/command.h"
#include "common/config/config.h"

int main(int argc, char** argv) {
  using namespace dtd3::app;
  CLI::App app{"dtd3: Dynamic-TD3 safe reinforcement learning for UAV path planning over DDS"};
  app.require_subcommand(1);
  std::vector<Command> commands = {AddLaunchCommand(&app),     AddReplayCommand(&app),  AddLearnerCommand(&app),
                                   AddActorCommand(&app),      AddMonitorCommand(&app), AddEvalCommand(&app),
                                   AddBenchCommand(&app),      AddPlotCommand(&app),    AddPretrainAtremCommand(&app),
                                   AddExperimentCommand(&app), AddExportCommand(&app)};
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string names;
    for (const Command& c : commands) {
      known = known || c.app->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + c.app->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "dtd3: unknown subcommand '%s' (one of: %s; see dtd3 --help)\n", argv[1], names.c_str());
      return kExitBadInput;
    }
  }
  return RunCommands(app, commands, argc, argv);
}
