// The command line of an executable made of Commands (app/command.h): parse,
// run the chosen command, and map what it throws to the exit status (0 ok,
// 1 runtime failure, 2 bad input) with one line on stderr. Used by `dtd3`
// (app/main.cc) and the lean `dtd3-actor` (app/actor_main.cc).
#ifndef DTD3_APP_CLI_MAIN_H_
#define DTD3_APP_CLI_MAIN_H_

#include <vector>

#include "app/command.h"

namespace dtd3::app {

// A command whose app is `app` itself runs when the top level parsed.
int RunCommands(CLI::App& app, const std::vector<Command>& commands, int argc, char** argv);

}  // namespace dtd3::app

#endif  // DTD3_APP_CLI_MAIN_H_
