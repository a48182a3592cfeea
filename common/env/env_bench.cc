#include "common/env/env_bench.h"

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "common/env/rng.h"
#include "common/env/uav_env.h"
#include "common/env/vec_env.h"

namespace dtd3::env {
namespace {

using Clock = std::chrono::steady_clock;

void PrintLine(std::ostream& out, const char* name, const char* observation, double value) {
  char buf[200];
  std::snprintf(buf, sizeof(buf),
                "{\"bench\": \"env\", \"metric\": \"steps_per_s\", \"case\": \"%s\", \"observation\": \"%s\", "
                "\"value\": %.0f, \"unit\": \"steps/s\"}",
                name, observation, value);
  out << buf << '\n';
  out.flush();
}

void PrintRatio(std::ostream& out, const char* name, double value) {
  char buf[200];
  std::snprintf(buf, sizeof(buf),
                "{\"bench\": \"env\", \"metric\": \"ratio_to_paper_observation\", \"case\": \"%s\", "
                "\"value\": %.3f}",
                name, value);
  out << buf << '\n';
  out.flush();
}

// Runs `step` (which returns the env steps it made) in chunks until
// `seconds` have passed; returns env steps per second.
template <typename StepFn>
double Measure(double seconds, int chunk, StepFn step) {
  const Clock::time_point start = Clock::now();
  long long steps = 0;
  double elapsed = 0.0;
  do {
    for (int i = 0; i < chunk; ++i) steps += step();
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < seconds);
  return static_cast<double>(steps) / elapsed;
}

// Steps/s of one UavEnv and of a 16-copy VecEnv on `env_config`.
struct Rates {
  double single = 0.0, vec16 = 0.0;
};

Rates MeasureLayout(const config::EnvConfig& env_config, double seconds_per_case) {
  Rng action_rng(12345);
  Rates rates;
  {
    UavEnv env(env_config);
    float obs[kMaxObsDim];
    float action[kActDim];
    uint64_t episode = 0;
    env.Reset(episode, obs);
    rates.single = Measure(seconds_per_case, 4096, [&] {
      action[0] = static_cast<float>(2.0 * action_rng.Uniform() - 1.0);
      action[1] = static_cast<float>(2.0 * action_rng.Uniform() - 1.0);
      env.Step(action, obs);
      if (env.done()) env.Reset(++episode, obs);
      return 1;
    });
  }
  {
    constexpr int kEnvs = 16;
    VecEnv vec(env_config, kEnvs, 1);
    std::vector<float> obs(kEnvs * vec.obs_dim()), final_obs(kEnvs * vec.obs_dim());
    std::vector<float> actions(kEnvs * kActDim);
    std::vector<StepResult> results(kEnvs);
    std::vector<EpisodeMetrics> metrics(kEnvs);
    vec.Reset(obs.data());
    rates.vec16 = Measure(seconds_per_case, 256, [&] {
      for (float& a : actions) a = static_cast<float>(2.0 * action_rng.Uniform() - 1.0);
      vec.Step(actions.data(), obs.data(), final_obs.data(), results.data(), metrics.data());
      return kEnvs;
    });
  }
  return rates;
}

}  // namespace

void RunEnvBench(std::ostream& out, double seconds_per_case) {
  const config::EnvConfig defaults;  // s3d5 defaults, the default observation
  const std::string name = config::EnvConfig::ObservationLayout_Name(defaults.observation());
  const Rates rates = MeasureLayout(defaults, seconds_per_case);
  PrintLine(out, "single", name.c_str(), rates.single);
  PrintLine(out, "vec16", name.c_str(), rates.vec16);
  if (defaults.observation() == config::EnvConfig::PAPER) return;
  // The reference in the same run: the same scenario with the paper's 29 values.
  config::EnvConfig paper = defaults;
  paper.set_observation(config::EnvConfig::PAPER);
  const Rates reference = MeasureLayout(paper, seconds_per_case);
  PrintLine(out, "single", "PAPER", reference.single);
  PrintLine(out, "vec16", "PAPER", reference.vec16);
  PrintRatio(out, "single", rates.single / reference.single);
  PrintRatio(out, "vec16", rates.vec16 / reference.vec16);
}

}  // namespace dtd3::env
