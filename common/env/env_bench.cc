#include "common/env/env_bench.h"

#include <chrono>
#include <cstdio>
#include <vector>

#include "common/env/rng.h"
#include "common/env/uav_env.h"
#include "common/env/vec_env.h"

namespace dtd3::env {
namespace {

using Clock = std::chrono::steady_clock;

void PrintLine(std::ostream& out, const char* name, double value) {
  char buf[160];
  std::snprintf(buf, sizeof(buf),
                "{\"bench\": \"env\", \"metric\": \"steps_per_s\", \"case\": \"%s\", "
                "\"value\": %.0f, \"unit\": \"steps/s\"}",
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

}  // namespace

void RunEnvBench(std::ostream& out, double seconds_per_case) {
  const config::EnvConfig config;  // s3d5 defaults
  Rng action_rng(12345);

  {
    UavEnv env(config);
    float obs[kMaxObsDim];
    float action[kActDim];
    uint64_t episode = 0;
    env.Reset(episode, obs);
    const double rate = Measure(seconds_per_case, 4096, [&] {
      action[0] = static_cast<float>(2.0 * action_rng.Uniform() - 1.0);
      action[1] = static_cast<float>(2.0 * action_rng.Uniform() - 1.0);
      env.Step(action, obs);
      if (env.done()) env.Reset(++episode, obs);
      return 1;
    });
    PrintLine(out, "single", rate);
  }

  {
    constexpr int kEnvs = 16;
    VecEnv vec(config, kEnvs, 1);
    std::vector<float> obs(kEnvs * vec.obs_dim()), final_obs(kEnvs * vec.obs_dim());
    std::vector<float> actions(kEnvs * kActDim);
    std::vector<StepResult> results(kEnvs);
    std::vector<EpisodeMetrics> metrics(kEnvs);
    vec.Reset(obs.data());
    const double rate = Measure(seconds_per_case, 256, [&] {
      for (float& a : actions) a = static_cast<float>(2.0 * action_rng.Uniform() - 1.0);
      vec.Step(actions.data(), obs.data(), final_obs.data(), results.data(), metrics.data());
      return kEnvs;
    });
    PrintLine(out, "vec16", rate);
  }
}

}  // namespace dtd3::env
