#include "app/cli_main.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>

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

int RunCommands(CLI::App& app, const std::vector<Command>& commands, int argc, char** argv) {
  // "dtd3 actor: error: ..." for a subcommand, "dtd3-actor: error: ..." for
  // an executable with one command at its top level.
  auto who = [&app](const Command& c) { return c.app == &app ? app.get_name() : "dtd3 " + c.app->get_name(); };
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
      std::fprintf(stderr, "%s: error: %s\n", who(c).c_str(), e.message.c_str());
      return kExitBadInput;
    } catch (const dtd3::config::ConfigError& e) {
      // A setting checked when a role starts (e.g. transport.weights_key_file).
      std::fprintf(stderr, "%s: error: %s\n", who(c).c_str(), e.what());
      return kExitBadInput;
    } catch (const std::invalid_argument& e) {
      // Raised for settings only checkable at run time (a Fast DDS profile name, a checkpoint's shape).
      std::fprintf(stderr, "%s: error: %s\n", who(c).c_str(), e.what());
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: fatal: %s\n", who(c).c_str(), e.what());
      return kExitFailure;
    }
  }
  return kExitBadInput;
}

}  // namespace dtd3::app
