// Subcommands of the `dtd3` executable (git style). Each Add*Command
// registers its options on `parent` and returns the function to run when it
// was chosen. Exit status: 0 ok, 1 runtime failure, 2 bad input.
#ifndef DTD3_APP_COMMAND_H_
#define DTD3_APP_COMMAND_H_

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "idl/config.pb.h"

namespace dtd3::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
// The role stopped to be started again (EX_TEMPFAIL): dtd3 launch
// restarts it like any failure (a shared-memory port cut off, docs/QOS.md).
inline constexpr int kExitRestart = 75;

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// --config FILE and repeated --set path=value, shared by every subcommand.
struct ConfigOptions {
  std::string path;
  std::vector<std::string> overrides;
  void AddTo(CLI::App* app);
  // Loads and validates; on a ConfigError prints it and throws BadInput.
  config::Config Load() const;
};

// Thrown for bad user input; main prints nothing more and exits 2.
struct BadInput {
  std::string message;
};

Command AddEvalCommand(CLI::App* parent);
Command AddBenchCommand(CLI::App* parent);
Command AddReplayCommand(CLI::App* parent);
Command AddLearnerCommand(CLI::App* parent);
Command AddActorCommand(CLI::App* parent);
Command AddLaunchCommand(CLI::App* parent);
Command AddMonitorCommand(CLI::App* parent);
Command AddPlotCommand(CLI::App* parent);
Command AddPretrainAtremCommand(CLI::App* parent);
Command AddExperimentCommand(CLI::App* parent);
Command AddExportCommand(CLI::App* parent);

}  // namespace dtd3::app

#endif  // DTD3_APP_COMMAND_H_
