// dtd3 pretrain-atrem: trains the ATREM predictor offline on hindsight
// labels from simulated episodes (common/perception/atrem_data.h) and
// writes a model directory (common/perception/atrem_model.h) that
// perception.atrem_init points actors and `dtd3 eval` at.
//
// Data: --episodes training episodes (seeds 1..N) of the configuration's
// scenario, flown by the scripted weaving UAV of GenerateAtremDataset, and
// --holdout-episodes more with seeds from 1,000,001 for the report. Each
// step samples perception.predictor.batch_size labels uniformly. Prints one
// JSON line: held-out RMSE at the horizon of ATREM, constant velocity and
// the filter's extrapolation, on all samples and on manoeuvring ones.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "app/command.h"
#include "common/nn/policy.h"
#include "common/perception/atrem.h"
#include "common/perception/atrem_data.h"
#include "common/perception/atrem_model.h"
#include "common/perception/atrem_trainer.h"
#include "common/util/logging.h"

namespace dtd3::app {
namespace {

struct PretrainArgs {
  ConfigOptions config;
  std::string out;
  int episodes = 200;
  int holdout_episodes = 30;
  int steps = 2000;
};

double Rmse(const std::vector<float>& pred, const std::vector<float>& target, const std::vector<float>& mask_m,
            bool manoeuvring_only, int* count) {
  double sse = 0;
  *count = 0;
  const int n = static_cast<int>(mask_m.size());
  for (int i = 0; i < n; ++i) {
    if (manoeuvring_only && mask_m[i] <= 0.5f) continue;
    const double dx = pred[2 * i] - target[2 * i], dy = pred[2 * i + 1] - target[2 * i + 1];
    sse += dx * dx + dy * dy;
    ++*count;
  }
  return *count > 0 ? std::sqrt(sse / *count) : 0.0;
}

int RunPretrain(const PretrainArgs& args) {
  if (args.episodes < 1 || args.holdout_episodes < 1 || args.steps < 1) {
    throw BadInput{"--episodes (" + std::to_string(args.episodes) + "), --holdout-episodes (" +
                   std::to_string(args.holdout_episodes) + ") and --steps (" + std::to_string(args.steps) +
                   ") must be >= 1"};
  }
  const config::Config cfg = args.config.Load();
  nn::SetTorchThreads(1);
  const auto& pc = cfg.perception().predictor();
  const perception::AtremShape shape = perception::AtremShape::FromConfig(cfg.perception(), cfg.env());
  const auto start = std::chrono::steady_clock::now();
  const perception::AtremDataset train = perception::GenerateAtremDataset(cfg, {args.episodes, 1});
  const perception::AtremDataset holdout = perception::GenerateAtremDataset(cfg, {args.holdout_episodes, 1000001});
  if (train.size() == 0 || holdout.size() == 0) {
    throw BadInput{"the scenario produced no labelled threat tracks (env.dynamic_obstacles is 0?)"};
  }
  spdlog::info("pretrain-atrem: {} training samples from {} episodes, {} held out; shape {}", train.size(),
                   args.episodes, holdout.size(), shape.DebugString());
  perception::AtremPredictor predictor(shape, pc.seed());
  perception::AtremTrainer trainer(&predictor, pc.learning_rate(), pc.seed());
  double loss = 0;
  for (int s = 0; s < args.steps; ++s) {
    loss = trainer.StepOnSample(train, pc.batch_size());
    if ((s + 1) % 500 == 0) spdlog::info("pretrain-atrem: step {} loss {:.3f}", s + 1, loss);
  }
  const int n = holdout.size();
  std::vector<float> disp(2 * static_cast<size_t>(n)), sigma(n), conf(n);
  predictor.Forward(holdout.inputs.data(), n, {disp.data(), sigma.data(), conf.data()});
  int n_all = 0, n_man = 0;
  const double atrem_all = Rmse(disp, holdout.target_m, holdout.manoeuvre_m, false, &n_all);
  const double atrem_man = Rmse(disp, holdout.target_m, holdout.manoeuvre_m, true, &n_man);
  const double cv_all = Rmse(holdout.cv_m, holdout.target_m, holdout.manoeuvre_m, false, &n_all);
  const double cv_man = Rmse(holdout.cv_m, holdout.target_m, holdout.manoeuvre_m, true, &n_man);
  const double kf_all = Rmse(holdout.kf_m, holdout.target_m, holdout.manoeuvre_m, false, &n_all);
  const double kf_man = Rmse(holdout.kf_m, holdout.target_m, holdout.manoeuvre_m, true, &n_man);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  char note[256];
  std::snprintf(note, sizeof(note), "pretrain-atrem: %d steps on %d samples from %d episodes, final loss %.3f",
                args.steps, train.size(), args.episodes, loss);
  if (const util::Status st = perception::SaveAtremModel(args.out, predictor, note); !st.ok()) {
    spdlog::error("{}", st.message());
    return kExitFailure;
  }
  std::printf(
      "{\"pretrain_atrem\":\"%s\",\"steps\":%d,\"train_samples\":%d,\"holdout_samples\":%d,"
      "\"manoeuvring_samples\":%d,\"final_loss\":%.4f,\"rmse_m\":{\"atrem\":%.3f,\"cv\":%.3f,\"filter\":%.3f},"
      "\"rmse_manoeuvring_m\":{\"atrem\":%.3f,\"cv\":%.3f,\"filter\":%.3f},\"seconds\":%.1f}\n",
      args.out.c_str(), args.steps, train.size(), n, n_man, loss, atrem_all, cv_all, kf_all, atrem_man, cv_man,
      kf_man, seconds);
  return kExitOk;
}

}  // namespace

Command AddPretrainAtremCommand(CLI::App* parent) {
  auto args = std::make_shared<PretrainArgs>();
  CLI::App* app = parent->add_subcommand(
      "pretrain-atrem",
      "train the ATREM threat predictor offline on simulated episodes and write a model directory for "
      "perception.atrem_init");
  args->config.AddTo(app);
  app->add_option("--out", args->out, "model directory to write (replaced atomically)")->required()->type_name("DIR");
  app->add_option("--episodes", args->episodes, "training episodes (seeds 1..N)")->capture_default_str();
  app->add_option("--holdout-episodes", args->holdout_episodes, "held-out episodes for the report")
      ->capture_default_str();
  app->add_option("--steps", args->steps, "optimiser steps (batch perception.predictor.batch_size)")
      ->capture_default_str();
  return {app, [args] { return RunPretrain(*args); }};
}

}  // namespace dtd3::app
