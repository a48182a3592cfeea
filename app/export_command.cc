// dtd3 export: a checkpoint's actor as TorchScript plus a manifest
// (learner/policy_export.h), for running it outside this project.
#include <cstdio>
#include <memory>

#include "app/checkpoint_input.h"
#include "app/command.h"
#include "learner/policy_export.h"

namespace dtd3::app {
namespace {

struct ExportArgs {
  ConfigOptions config;
  std::string checkpoint;
  std::string out;
};

int RunExport(const ExportArgs& args) {
  config::Config cfg = args.config.Load();
  const learner::CheckpointPolicy checkpoint = LoadCheckpointInto("export", args.checkpoint, args.config, &cfg);
  if (const util::Status st = learner::ExportPolicy(checkpoint, cfg, args.out); !st.ok()) {
    if (st.code() == util::StatusCode::kInvalidArgument) throw BadInput{st.message()};
    std::fprintf(stderr, "dtd3 export: error: %s\n", st.message().c_str());
    return kExitFailure;
  }
  std::printf("export: %s (%s, %d state values, %lld updates) -> %s/actor.pt, %s/manifest.json\n",
              args.checkpoint.c_str(), checkpoint.kind().c_str(), checkpoint.network().obs_dim(),
              static_cast<long long>(checkpoint.updates()), args.out.c_str(), args.out.c_str());
  return kExitOk;
}

}  // namespace

Command AddExportCommand(CLI::App* parent) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* app = parent->add_subcommand(
      "export",
      "write a checkpoint's actor as a TorchScript module (normaliser inside; torch.jit.load, torch::jit::load) "
      "and a JSON manifest (every input slot named, action bounds, agent kind, commit, evaluations)");
  args->config.AddTo(app);
  app->add_option("--checkpoint", args->checkpoint, "checkpoint directory written by the learner")->required();
  app->add_option("--out", args->out, "output directory (actor.pt, manifest.json)")->required();
  return {app, [args] { return RunExport(*args); }};
}

}  // namespace dtd3::app
