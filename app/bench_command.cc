// dtd3 bench <case>: benchmarks as JSON lines (never timed tests).
#include <iostream>

#include "app/bench/benches.h"
#include "app/command.h"
#include "common/env/env_bench.h"
#include "common/nn/policy.h"
#include "learner/learner_bench.h"
#include "replay_server/replay_bench.h"

namespace dtd3::app {
namespace {

struct BenchArgs {
  ConfigOptions config;
  double seconds = 2.0;
  int obs_dim = 44;
  int batch = 64;
  int threads = 1;
};

}  // namespace

Command AddBenchCommand(CLI::App* parent) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* app = parent->add_subcommand("bench", "benchmarks, one JSON line per case");
  app->require_subcommand(1);
  CLI::App* env = app->add_subcommand("env", "raw simulator steps/s on s3d5 (1 env and K = 16)");
  env->add_option("--seconds", args->seconds, "seconds per case")->check(CLI::PositiveNumber)->capture_default_str();
  CLI::App* replay = app->add_subcommand("replay", "replay table insert/sample rates against memcpy of the same bytes");
  CLI::App* learner = app->add_subcommand("learner", "TD3 updates/s and batched policy forwards/s");
  learner->add_option("--obs", args->obs_dim, "state size")->check(CLI::Range(1, 4096))->capture_default_str();
  learner->add_option("--batch", args->batch, "batch size")->check(CLI::Range(1, 65536))->capture_default_str();
  learner->add_option("--threads", args->threads, "torch threads")->check(CLI::Range(1, 64))->capture_default_str();
  CLI::App* transport =
      app->add_subcommand("transport", "synthetic actors -> replay server: stored transitions/s vs raw DDS");
  CLI::App* weights = app->add_subcommand("weights", "weights publish-to-applied latency, 1 and 4 subscribers");
  CLI::App* e2e = app->add_subcommand("e2e", "local clusters with 1, 2, 4 actors: env steps/s, updates/s");
  CLI::App* perception = app->add_subcommand(
      "perception", "per env step on s3d5, K = 1, 16, 64: simulator, PAG-KF pipeline, whole actor tick");
  for (CLI::App* sub : {transport, weights, e2e, perception}) {
    args->config.AddTo(sub);
    sub->add_option("--seconds", args->seconds, "seconds per case")->check(CLI::PositiveNumber)->capture_default_str();
  }
  return {app, [=] {
            if (transport->parsed())
              return dtd3::bench::RunTransportBench(args->config.Load(), std::cout, args->seconds);
            if (weights->parsed()) return dtd3::bench::RunWeightsBench(args->config.Load(), std::cout, args->seconds);
            if (e2e->parsed()) return dtd3::bench::RunE2eBench(args->config.Load(), std::cout, args->seconds);
            if (perception->parsed()) {
              return dtd3::bench::RunPerceptionBench(args->config.Load(), std::cout, args->seconds);
            }
            if (env->parsed()) dtd3::env::RunEnvBench(std::cout, args->seconds);
            if (replay->parsed()) dtd3::replay::RunReplayBench(std::cout);
            if (learner->parsed()) {
              nn::SetTorchThreads(args->threads);
              dtd3::learner::RunLearnerBench(std::cout, args->obs_dim, args->batch, args->threads);
            }
            return kExitOk;
          }};
}

}  // namespace dtd3::app
