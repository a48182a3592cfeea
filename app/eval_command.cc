// dtd3 eval: fixed-seed evaluation of a policy, Table I metrics as JSON and
// Markdown, optional pictures.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "app/checkpoint_input.h"
#include "app/command.h"
#include "common/config/config.h"
#include "common/env/types.h"
#include "common/eval/evaluator.h"
#include "common/nn/policy.h"
#include "common/planners/apf_planner.h"
#include "common/planners/mpc_planner.h"
#include "common/render/episode_renderer.h"

namespace dtd3::app {
namespace {

struct EvalArgs {
  ConfigOptions config;
  std::string policy;  // apf, mpc, mpc-oracle, checkpoint; default apf, or checkpoint with --checkpoint
  std::string checkpoint;
  int episodes = 0;   // 0 = eval.episodes of the configuration
  int64_t seed = -1;  // -1 = eval.seed of the configuration
  std::string report_path;
  std::string episodes_csv_path;
  std::string render_dir;
  int render_episodes = 0;  // 0 = every episode
};

void WriteFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

int RunEval(const EvalArgs& args) {
  config::Config cfg = args.config.Load();
  if (args.episodes < 0) throw BadInput{"--episodes (" + std::to_string(args.episodes) + ") must be > 0"};
  if (args.episodes > 0) cfg.mutable_eval()->set_episodes(args.episodes);
  if (args.seed >= 0) cfg.mutable_eval()->set_seed(static_cast<uint64_t>(args.seed));

  std::unique_ptr<policy::BatchPolicy> policy;
  const std::string kind = args.policy.empty() ? (args.checkpoint.empty() ? "apf" : "checkpoint") : args.policy;
  if (kind != "checkpoint" && !args.checkpoint.empty()) {
    throw BadInput{"--checkpoint goes with --policy checkpoint, not " + kind};
  }
  if (kind == "apf") {
    policy = std::make_unique<planners::ApfPlanner>(cfg.env());
  } else if (kind == "mpc" || kind == "mpc-oracle") {
    policy = std::make_unique<planners::MpcPlanner>(
        cfg.env(), cfg.mpc(),
        kind == "mpc" ? planners::MpcPlanner::Mode::kObservation : planners::MpcPlanner::Mode::kOracle);
  } else if (kind == "checkpoint") {
    if (args.checkpoint.empty()) throw BadInput{"--policy checkpoint needs --checkpoint DIR"};
    const learner::CheckpointPolicy checkpoint = LoadCheckpointInto("eval", args.checkpoint, args.config, &cfg);
    nn::SetTorchThreads(1);
    policy = OrBadInput(checkpoint.MakePolicy(cfg, cfg.eval().num_envs()));
  } else {
    throw BadInput{"--policy (" + kind + ") must be one of: apf, mpc, mpc-oracle, checkpoint"};
  }

  eval::EvalOptions options;
  options.episodes = cfg.eval().episodes();
  options.seed = cfg.eval().seed();
  options.num_envs = cfg.eval().num_envs();
  if (!args.render_dir.empty()) {
    options.trace_episodes = args.render_episodes > 0 ? args.render_episodes : options.episodes;
  }
  const eval::EvalResult result = eval::Evaluate(cfg.env(), policy.get(), options);
  report::EvalReport report = eval::Aggregate(result.episodes);
  report.set_scenario(cfg.scenario());
  report.set_policy(policy->name());
  report.set_seed(options.seed);
  report.set_checkpoint(args.checkpoint);
  report.set_decision_ms(result.decision_ms);

  std::printf("%s", eval::ReportToMarkdown(report).c_str());
  std::printf("decision: %.3f ms per decision (%s, mean wall clock per copy per tick over %lld decisions)\n",
              result.decision_ms, policy->name().c_str(), static_cast<long long>(result.decisions));
  if (!args.report_path.empty()) {
    WriteFileAtomically(args.report_path, eval::ReportToJson(report));
    std::printf("report: %s\n", args.report_path.c_str());
  }
  if (!args.episodes_csv_path.empty()) {
    WriteFileAtomically(args.episodes_csv_path, eval::EpisodesToCsv(result.episodes));
    std::printf("episodes: %s\n", args.episodes_csv_path.c_str());
  }
  if (!args.render_dir.empty()) {
    std::filesystem::create_directories(args.render_dir);
    for (const auto& trace : result.traces) {
      char name[64], title[256];
      std::snprintf(name, sizeof name, "episode_%04d.png", trace.episode);
      std::snprintf(title, sizeof title, "%s  %s  episode %d: %s after %d steps (cost %.0f, min gap %.1f m)",
                    cfg.scenario().c_str(), policy->name().c_str(), trace.episode,
                    env::OutcomeName(trace.metrics.outcome), trace.metrics.steps, trace.metrics.episode_cost,
                    trace.metrics.min_gap_m);
      render::RenderEpisodePng(trace, cfg.env().arena_size_m(), cfg.env().goal_radius_m(), title,
                               (std::filesystem::path(args.render_dir) / name).string());
    }
    std::printf("pictures: %zu in %s\n", result.traces.size(), args.render_dir.c_str());
  }
  return kExitOk;
}

}  // namespace

Command AddEvalCommand(CLI::App* parent) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* app = parent->add_subcommand("eval", "fixed-seed evaluation of a policy (Table I metrics)");
  args->config.AddTo(app);
  app->add_option("--policy", args->policy,
                  "policy to evaluate: apf (classical potential field, the default), mpc (sampling model-predictive "
                  "control on the observation, settings mpc.*), mpc-oracle (the same fed with the simulator's ground "
                  "truth: an upper bound, not deployable) or checkpoint (with --checkpoint)");
  app->add_option("--checkpoint", args->checkpoint, "learned policy: a checkpoint directory written by the learner");
  app->add_option("--episodes", args->episodes, "episodes (default: eval.episodes)");
  app->add_option("--seed", args->seed, "base seed; episode e uses MixSeed(seed, e) (default: eval.seed)");
  app->add_option("--report", args->report_path, "write the aggregated metrics as JSON to FILE");
  app->add_option("--episodes-csv", args->episodes_csv_path,
                  "write one CSV row per episode to FILE (episode, outcome, steps, cost, min gap, return, flight time)");
  app->add_option("--render", args->render_dir, "write one PNG per episode into DIR");
  app->add_option("--render-episodes", args->render_episodes, "with --render: only the first N episodes")
      ->check(CLI::NonNegativeNumber);
  return {app, [args] { return RunEval(*args); }};
}

}  // namespace dtd3::app
