// dtd3 eval: fixed-seed evaluation of a policy, Table I metrics as JSON and
// Markdown, optional pictures.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "app/command.h"
#include "common/config/config.h"
#include "common/config/policy_input.h"
#include "common/env/types.h"
#include "common/eval/evaluator.h"
#include "common/nn/policy.h"
#include "common/perception/front_end.h"
#include "common/planners/apf_planner.h"
#include "common/planners/mpc_planner.h"
#include "common/policy/network_policy.h"
#include "common/perception/pipeline_policy.h"
#include "common/policy/state_dim.h"
#include "common/render/episode_renderer.h"
#include "learner/checkpoint.h"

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

// The checkpoint says what its policy's input means (policy_input.textproto,
// written by the learner): its settings replace the configuration's, a
// contradicting --set is refused. An older checkpoint without the record is
// evaluated with the configuration as given, and the user is told what to
// pass if it was trained otherwise.
void TakePolicyInputFromCheckpoint(const EvalArgs& args, const std::string& resolved, config::Config* cfg) {
  const util::StatusOr<std::optional<config::Config>> record = config::ReadPolicyInput(resolved);
  if (!record.ok()) throw BadInput{"--checkpoint " + args.checkpoint + ": " + record.status().message()};
  try {
    if (!record->has_value()) {
      std::fprintf(stderr,
                   "eval: warning: checkpoint %s does not record its policy-input settings (written by an older "
                   "build); evaluating it with this configuration's env.observation %s, perception.pag_kf %s, "
                   "perception.atrem %s. If it was trained otherwise, pass the training run's configuration: "
                   "--config <run dir>/config.textproto\n",
                   args.checkpoint.c_str(), config::EnvConfig::ObservationLayout_Name(cfg->env().observation()).c_str(),
                   cfg->perception().pag_kf() ? "true" : "false", cfg->perception().atrem() ? "true" : "false");
      return;
    }
    for (const config::InputDifference& d : config::ResolvePolicyInput(**record, args.config.overrides, cfg)) {
      std::fprintf(stderr, "eval: %s %s, as the checkpoint was trained (the configuration says %s)\n", d.field.c_str(),
                   d.saved.c_str(), d.given.c_str());
    }
    config::Validate(*cfg);
  } catch (const std::exception& e) {
    throw BadInput{"--checkpoint " + args.checkpoint + ": " + e.what()};
  }
}

int RunEval(const EvalArgs& args) {
  config::Config cfg = args.config.Load();
  if (args.episodes < 0) throw BadInput{"--episodes (" + std::to_string(args.episodes) + ") must be > 0"};
  if (args.episodes > 0) cfg.mutable_eval()->set_episodes(args.episodes);
  if (args.seed >= 0) cfg.mutable_eval()->set_seed(static_cast<uint64_t>(args.seed));

  std::unique_ptr<nn::PolicyNetwork> network;
  std::unique_ptr<policy::BatchPolicy> network_policy;  // behind the perception pipeline, if any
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
    // Expected failures of the checkpoint's files are Statuses; here, at
    // the app's boundary, they become bad input (exit status 2).
    auto or_bad_input = [&args](auto result) {
      if (!result.ok()) throw BadInput{"--checkpoint " + args.checkpoint + ": " + result.status().message()};
      return std::move(result).value();
    };
    network = or_bad_input(learner::LoadPolicyFromCheckpoint(args.checkpoint));
    const std::string resolved = or_bad_input(learner::ResolveCheckpointDir(args.checkpoint));
    const std::string kind_name = or_bad_input(learner::ReadManifest(resolved)).kind;
    TakePolicyInputFromCheckpoint(args, resolved, &cfg);
    const policy::PolicyStateLayout layout = policy::PolicyStateLayoutFor(cfg);
    if (network->obs_dim() != layout.size()) {
      throw BadInput{"--checkpoint " + args.checkpoint + ": its policy takes " + std::to_string(network->obs_dim()) +
                     " inputs, but the policy state of this configuration has " + std::to_string(layout.size()) +
                     " (env.observation " + config::EnvConfig::ObservationLayout_Name(cfg.env().observation()) +
                     ", perception.pag_kf " + (cfg.perception().pag_kf() ? "true" : "false") + ", perception.atrem " +
                     (cfg.perception().atrem() ? "true" : "false") +
                     "); evaluate with the configuration the run was trained with"};
    }
    nn::SetTorchThreads(1);
    // Named after the agent that trained it (TD3, ITD3, ...), for the results table.
    network_policy = std::make_unique<policy::NetworkPolicy>(network.get(), kind_name);
    if (layout.raw()) {
      policy = std::move(network_policy);
    } else {
      // The same front end the actors ran: the policy sees filtered states.
      // With ATREM: the model of the checkpoint's bundle (saved beside the
      // policy by a learner that trained it online), else atrem_init.
      std::string atrem_dir;
      if (cfg.perception().atrem()) {
        const std::string saved = resolved + "/atrem";
        if (std::filesystem::exists(saved + "/atrem_manifest.txt")) {
          atrem_dir = saved;
        } else if (cfg.perception().atrem_init().empty()) {
          throw BadInput{"--checkpoint " + args.checkpoint + " has no ATREM model (" + saved +
                         ") and perception.atrem_init is empty: its policy would run with an untrained ATREM"};
        }
      }
      std::unique_ptr<perception::ObservationPipeline> front_end;
      try {
        front_end = perception::BuildPerceptionFrontEnd(cfg, cfg.eval().num_envs(), atrem_dir).pipeline;
      } catch (const std::runtime_error& e) {  // the model does not fit the configuration
        throw BadInput{e.what()};
      }
      policy = std::make_unique<perception::PipelinePolicy>(std::move(front_end), network_policy.get());
    }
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
