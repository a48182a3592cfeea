// dtd3: one executable, one subcommand per role.
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/command.h"
#include "common/config/config.h"

namespace dtd3::app {

void ConfigOptions::AddTo(CLI::App* app) {
  app->add_option("--config", path, "configuration file (protobuf text format, e.g. deploy/configs/s3d5.textproto)")
      ->check(CLI::ExistingFile);
  app->add_option("--set", overrides, "override one field: --set env.dynamic_obstacles=4 (repeatable)")
      ->type_name("PATH=VALUE");
}

config::Config ConfigOptions::Load() const {
  try {
    return config::LoadConfig(path, overrides);
  } catch (const config::ConfigError& e) {
    throw BadInput{e.what()};
  }
}

}  // namespace dtd3::app

int main(int argc, char** argv) {
  using namespace dtd3::app;
  CLI::App app{"dtd3: Dynamic-TD3 safe reinforcement learning for UAV path planning over DDS"};
  app.require_subcommand(1);
  std::vector<Command> commands = {AddLaunchCommand(&app),    AddReplayCommand(&app),  AddLearnerCommand(&app),
                                   AddActorCommand(&app),     AddMonitorCommand(&app), AddEvalCommand(&app),
                                   AddBenchCommand(&app),     AddPlotCommand(&app),    AddPretrainAtremCommand(&app),
                                   AddExperimentCommand(&app)};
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  for (const Command& c : commands) {
    if (!c.app->parsed()) continue;
    try {
      return c.run();
    } catch (const BadInput& e) {
      std::fprintf(stderr, "dtd3 %s: error: %s\n", c.app->get_name().c_str(), e.message.c_str());
      return kExitBadInput;
    } catch (const dtd3::config::ConfigError& e) {
      // A setting checked when a role starts (e.g. transport.weights_key_file).
      std::fprintf(stderr, "dtd3 %s: error: %s\n", c.app->get_name().c_str(), e.what());
      return kExitBadInput;
    } catch (const std::invalid_argument& e) {
      // Raised for settings only checkable at run time (a Fast DDS profile name, a checkpoint's shape).
      std::fprintf(stderr, "dtd3 %s: error: %s\n", c.app->get_name().c_str(), e.what());
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "dtd3 %s: fatal: %s\n", c.app->get_name().c_str(), e.what());
      return kExitFailure;
    }
  }
  return kExitBadInput;
}
