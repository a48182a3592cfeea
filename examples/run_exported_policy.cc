// Drives one episode of the simulator with a policy written by `dtd3 export`:
// the TorchScript actor (torch::jit::load) on the simulator's C++ API
// (common/env/uav_env.h), after checking that the export's manifest fits
// the environment.
//
//   run_exported_policy EXPORT_DIR [CONFIG.textproto | ""] [SEED] [path=value ...]
//
// Prints one line: outcome, steps, return, cost. Exit status 2 when the
// manifest does not fit the environment (another observation layout or
// front end) or the arguments are bad.
#include <torch/script.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/env/types.h"
#include "common/env/uav_env.h"
#include "learner/policy_export.h"

int main(int argc, char** argv) {
  using namespace dtd3;  // NOLINT
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s EXPORT_DIR [CONFIG.textproto] [SEED] [path=value ...]\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  const std::string config_path = argc > 2 ? argv[2] : "";
  const uint64_t seed = argc > 3 ? std::stoull(argv[3]) : 1;
  config::Config cfg;
  try {
    cfg = config::LoadConfig(config_path, std::vector<std::string>(argv + std::min(argc, 4), argv + argc));
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "run_exported_policy: %s\n", e.what());
    return 2;
  }
  std::ifstream in(dir + "/manifest.json");
  std::stringstream manifest;
  manifest << in.rdbuf();
  if (const util::Status st = learner::CheckExportFits(manifest.str(), cfg); !st.ok()) {
    std::fprintf(stderr, "run_exported_policy: %s/manifest.json: %s\n", dir.c_str(), st.message().c_str());
    return 2;
  }
  torch::jit::Module actor = torch::jit::load(dir + "/actor.pt");
  torch::NoGradGuard no_grad;

  env::UavEnv env(cfg.env());
  std::vector<float> obs(env.obs_dim());
  env.Reset(seed, obs.data());
  env::StepResult result;
  int steps = 0;
  double ret = 0, cost = 0;
  do {
    const torch::Tensor state = torch::from_blob(obs.data(), {1, env.obs_dim()}, torch::kFloat32);
    const torch::Tensor action = actor.forward({state}).toTensor().contiguous();
    result = env.Step(action.data_ptr<float>(), obs.data());
    ++steps;
    ret += result.reward;
    cost += result.cost;
  } while (!result.terminated && !result.truncated);
  std::printf("outcome %s steps %d return %.3f cost %.1f\n", env::OutcomeName(result.outcome), steps, ret, cost);
  return 0;
}
