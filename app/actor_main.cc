// dtd3-actor: `dtd3 actor` without LibTorch. The same options and the same
// actor (actor/actor_service.h), linked against the torch-free builds of
// the policy network and of ATREM (dtd3_nn_lean, dtd3_atrem_lean), so one
// actor process is the simulator, the front end, the policy forward and
// DDS: a fraction of the resident memory of the full dtd3 (README,
// "Benchmarks"). `dtd3 launch` starts it for the actors when it is next to
// dtd3. It refuses to run if LibTorch is in the process anyway (a build
// mistake), so a lean actor that is not lean cannot pass unnoticed.
#include <cstdio>
#include <string>
#include <vector>

#include "app/cli_main.h"
#include "app/command.h"
#include "app/role_common.h"
#include "common/util/loaded_libraries.h"

int main(int argc, char** argv) {
  using namespace dtd3::app;
  if (const std::string torch = dtd3::util::MappedLibTorch(); !torch.empty()) {
    std::fprintf(stderr, "dtd3-actor: fatal: LibTorch is loaded (%s): this build of the lean actor is broken\n",
                 torch.c_str());
    return kExitFailure;
  }
  CLI::App app{"dtd3-actor: one actor (K environment copies) without LibTorch; the options of `dtd3 actor`",
               "dtd3-actor"};
  const std::vector<Command> commands = {AddActorOptions(&app)};
  return RunCommands(app, commands, argc, argv);
}
