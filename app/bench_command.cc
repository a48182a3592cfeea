// dtd3 bench <case>: benchmarks as JSON lines (never timed tests).
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "app/bench/benches.h"
#include "app/bench/learner_bench.h"
#include "app/command.h"
#include "common/env/env_bench.h"
#include "common/policy/state_dim.h"
#include "replay_server/replay_bench.h"

namespace dtd3::app {
namespace {

struct BenchArgs {
  ConfigOptions config;
  double seconds = 2.0;
  bool secure = false;  // bench transport --secure
  std::string transports = "shm,udp";  // bench transport lists, comma-separated
  std::string transport_actors;        // default: 1,2,4 (1,2 with --secure)
  std::string transport_cases = "raw,stored,wrapped,mixed";
  double sample_rate = 0;                         // bench transport --sample-rate (mixed case)
  std::string scale_actors = "1,2,4,8,16,32,64";  // bench scale
  double scale_seconds = 20.0;
  double scale_pace = 100.0;
  std::string scale_png;
  double learner_seconds = 1.0;
  // `bench learner` lists, comma-separated (validated by RunLearnerBench).
  // The defaults' agent and network (Dynamic-TD3 with the set encoder) at
  // the defaults' state size, beside the MLP kinds at the same size.
  std::string kinds = "dynamic_td3_set_encoder,td3,dynamic_td3,sac,ddpg";
  std::string obs = std::to_string(policy::PolicyStateDim(config::Config()));
  std::string batches = "64,256";
  bench::LearnerBenchOptions learner;
};

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

std::vector<int> IntList(const std::string& flag, const std::string& text) {
  std::vector<int> values;
  for (const std::string& item : SplitList(text)) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (end == item.c_str() || *end != '\0' || v < -(1L << 30) || v > (1L << 30)) {
      throw BadInput{flag + " (" + text + ") must be a comma-separated list of integers"};
    }
    values.push_back(static_cast<int>(v));
  }
  return values;
}

void AddLearnerOptions(CLI::App* learner, BenchArgs* args) {
  bench::LearnerBenchOptions& o = args->learner;
  learner
      ->add_option("--kinds", args->kinds,
                   "agents, comma-separated: td3, itd3, dynamic_td3, ddpg, sac, td3_ee, td3_set_encoder, "
                   "dynamic_td3_set_encoder")
      ->capture_default_str();
  learner->add_option("--obs", args->obs, "state sizes, comma-separated")->capture_default_str();
  learner->add_option("--batch", args->batches, "batch sizes, comma-separated")->capture_default_str();
  learner->add_option("--threads", o.threads, "torch threads (both sides), in [1, 64]")->capture_default_str();
  learner->add_option("--updates", o.updates, "timed updates per run (both sides)")->capture_default_str();
  learner->add_option("--warmup", o.warmup, "untimed updates before each run (both sides)")->capture_default_str();
  learner->add_option("--repetitions", o.repetitions, "paired repetitions (C++, then the reference) per size")
      ->capture_default_str();
  learner->add_flag("--is-weights,!--no-is-weights", o.is_weights,
                    "prioritized importance weights in every batch (default on)");
  learner->add_option("--seconds", args->learner_seconds, "seconds per sgemm and per policy-forward case")
      ->capture_default_str();
  learner->add_option("--reference-script", o.reference_script,
                      "the PyTorch reference (default: td3_update_reference.py next to this executable, else "
                      "<exe dir>/../share/dtd3/; a missing one means no reference and no ratio)");
  learner->add_option("--python", o.python, "interpreter for the reference (with torch)")->capture_default_str();
  learner
      ->add_option("--teacher-fraction", o.teacher_fraction,
                   "items of every batch labelled with a teacher action, in [0, 1]: 1 times the update a launched "
                   "run of the defaults does (actor.teacher_fraction 1, the teacher term on); above 0 there is no "
                   "reference and no FLOP count, which have no teacher term")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
}

}  // namespace

Command AddBenchCommand(CLI::App* parent) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* app = parent->add_subcommand("bench", "benchmarks, one JSON line per case");
  app->require_subcommand(1);
  CLI::App* env = app->add_subcommand("env", "raw simulator steps/s on s3d5 (1 env and K = 16), default observation against the paper's 29 values in the same run");
  env->add_option("--seconds", args->seconds, "seconds per case")->check(CLI::PositiveNumber)->capture_default_str();
  CLI::App* replay = app->add_subcommand(
      "replay", "replay table insert/sample rates against memcpy of the same bytes; snapshot stall at 1M items");
  auto replay_case = std::make_shared<std::string>("all");
  replay->add_option("--case", *replay_case, "all, core (insert/sample/update) or snapshot")
      ->check(CLI::IsMember({"all", "core", "snapshot"}))
      ->capture_default_str();
  CLI::App* learner = app->add_subcommand(
      "learner",
      "agent updates/s with the eager-PyTorch reference of the TD3 update run alongside, sgemm GFLOP/s, paired "
      "ratios, batched policy forwards/s (docs/BENCHMARKS.md)");
  AddLearnerOptions(learner, args.get());
  CLI::App* transport =
      app->add_subcommand("transport", "synthetic actors -> replay server: stored transitions/s (ingest only, and while a client samples) vs raw DDS");
  CLI::App* weights = app->add_subcommand("weights", "weights publish-to-applied latency, 1 and 4 subscribers, shm and udp");
  CLI::App* e2e = app->add_subcommand("e2e", "local clusters with 1, 2, 4 actors: env steps/s, updates/s");
  CLI::App* scale = app->add_subcommand(
      "scale",
      "local clusters of 1 ... 64 paced actor processes with the learner training: stored vs offered "
      "transitions/s, replay CPU per 1,000, weights latency p50/p99, credits, resident memory");
  args->config.AddTo(scale);
  scale->add_option("--actors", args->scale_actors, "actor process counts, comma-separated")->capture_default_str();
  scale->add_option("--seconds", args->scale_seconds, "measured seconds per point")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  scale->add_option("--pace", args->scale_pace, "env steps/s of every actor (actor.max_env_steps_per_s)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  scale->add_option("--png", args->scale_png, "also draw the curve into this PNG file");
  CLI::App* perception = app->add_subcommand(
      "perception", "per env step on s3d5, K = 1, 16, 64: simulator, PAG-KF pipeline, whole actor tick, ATREM forward "
      "(GFLOP/s against sgemm) and the tick with ATREM on");
  transport->add_flag("--secure", args->secure,
                      "measure the stored case plain and in secure mode (DDS Security from transport.security_dir) "
                      "in the same run, and their ratio");
  transport->add_option("--transports", args->transports, "transports, comma-separated: shm, udp")
      ->capture_default_str();
  transport->add_option("--actors", args->transport_actors,
                        "actor process counts, comma-separated (default 1,2,4; 1,2 with --secure)");
  transport
      ->add_option("--cases", args->transport_cases,
                   "cases, comma-separated: raw, stored (filling table), wrapped (a 65,536-item table that "
                   "has wrapped), mixed (stored while a client samples); ratios need raw")
      ->capture_default_str();
  transport
      ->add_option("--sample-rate", args->sample_rate,
                   "mixed case: the sampling client's pace in items/s (a learner at 300 updates/s of batch 64 "
                   "asks 19,200; 0 = as fast as its 4 requests in flight return)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  for (CLI::App* sub : {transport, weights, e2e, perception}) {
    args->config.AddTo(sub);
    sub->add_option("--seconds", args->seconds, "seconds per case")->check(CLI::PositiveNumber)->capture_default_str();
  }
  return {app, [=] {
            if (transport->parsed()) {
              const config::Config c = args->config.Load();
              if (args->secure && c.transport().security_dir().empty()) {
                throw BadInput{"bench transport --secure needs transport.security_dir: make one with "
                               "deploy/security/make_pki.sh DIR, then --set transport.security_dir=DIR"};
              }
              bench::TransportBenchOptions o;
              o.seconds_per_case = args->seconds;
              o.secure = args->secure;
              o.transports = SplitList(args->transports);
              o.actors = IntList("--actors", args->transport_actors.empty() ? (args->secure ? "1,2" : "1,2,4")
                                                                            : args->transport_actors);
              o.cases = SplitList(args->transport_cases);
              o.sample_items_per_s = args->sample_rate;
              try {
                return dtd3::bench::RunTransportBench(c, std::cout, o);
              } catch (const std::invalid_argument& e) {
                throw BadInput{e.what()};
              }
            }
            if (weights->parsed()) return dtd3::bench::RunWeightsBench(args->config.Load(), std::cout, args->seconds);
            if (e2e->parsed()) return dtd3::bench::RunE2eBench(args->config.Load(), std::cout, args->seconds);
            if (scale->parsed()) {
              bench::ScaleBenchOptions o;
              o.actors = IntList("--actors", args->scale_actors);
              o.seconds_per_case = args->scale_seconds;
              o.pace_env_steps_per_s = args->scale_pace;
              o.png = args->scale_png;
              try {
                return dtd3::bench::RunScaleBench(args->config.Load(), std::cout, o);
              } catch (const std::invalid_argument& e) {
                throw BadInput{e.what()};
              }
            }
            if (perception->parsed()) {
              return dtd3::bench::RunPerceptionBench(args->config.Load(), std::cout, args->seconds);
            }
            if (env->parsed()) dtd3::env::RunEnvBench(std::cout, args->seconds);
            if (replay->parsed() && *replay_case != "snapshot") dtd3::replay::RunReplayBench(std::cout);
            if (replay->parsed() && *replay_case != "core") dtd3::replay::RunReplaySnapshotBench(std::cout);
            if (learner->parsed()) {
              bench::LearnerBenchOptions o = args->learner;
              o.kinds = SplitList(args->kinds);
              o.obs = IntList("--obs", args->obs);
              o.batches = IntList("--batch", args->batches);
              o.seconds = args->learner_seconds;
              try {
                return bench::RunLearnerBench(o, std::cout);
              } catch (const std::invalid_argument& e) {
                throw BadInput{e.what()};
              }
            }
            return kExitOk;
          }};
}

}  // namespace dtd3::app
