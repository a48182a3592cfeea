// dtd3 bench <case>: benchmarks as JSON lines (never timed tests).
#include <iostream>

#include "app/command.h"
#include "common/env/env_bench.h"

namespace dtd3::app {
namespace {

struct BenchArgs {
  double seconds = 2.0;
};

}  // namespace

Command AddBenchCommand(CLI::App* parent) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* app = parent->add_subcommand("bench", "benchmarks, one JSON line per case");
  app->require_subcommand(1);
  CLI::App* env = app->add_subcommand("env", "raw simulator steps/s on s3d5 (1 env and K = 16)");
  env->add_option("--seconds", args->seconds, "seconds per case")->check(CLI::PositiveNumber)->capture_default_str();
  return {app, [args, env] {
            if (env->parsed()) dtd3::env::RunEnvBench(std::cout, args->seconds);
            return kExitOk;
          }};
}

}  // namespace dtd3::app
