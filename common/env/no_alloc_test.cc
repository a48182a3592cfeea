// Checks the "no allocation per Step" contract by counting every global
// operator new of this test binary.
#include <gtest/gtest.h>

#include <vector>

#include "common/env/rng.h"
#include "common/env/uav_env.h"
#include "common/env/vec_env.h"
#include "common/util/alloc_counter_test_util.h"

namespace dtd3::env {
namespace {

TEST(NoAllocTest, UavEnvStepAndResetDoNotAllocate) {
  const config::EnvConfig config;
  UavEnv env(config);
  float obs[kMaxObsDim];
  env.Reset(1, obs);
  Rng rng(3);
  const long before = dtd3::testing::Allocations();
  uint64_t episode = 1;
  for (int i = 0; i < 20000; ++i) {
    const float a[2] = {static_cast<float>(rng.Uniform(-1, 1)), static_cast<float>(rng.Uniform(-1, 1))};
    env.Step(a, obs);
    if (env.done()) env.Reset(++episode, obs);
  }
  EXPECT_EQ(dtd3::testing::Allocations() - before, 0);
  EXPECT_GT(episode, 5u);
}

TEST(NoAllocTest, VecEnvStepDoesNotAllocate) {
  const config::EnvConfig config;
  constexpr int k = 8;
  VecEnv vec(config, k, 2);
  std::vector<float> obs(k * vec.obs_dim()), final_obs(k * vec.obs_dim()), actions(k * kActDim, 0.5f);
  std::vector<StepResult> results(k);
  std::vector<EpisodeMetrics> metrics(k);
  vec.Reset(obs.data());
  // Final frames sized once (the obstacle counts are fixed without a curriculum).
  std::vector<SensorFrame> final_frames(k);
  for (int i = 0; i < k; ++i) final_frames[i] = vec.env(i).sensor();
  const long before = dtd3::testing::Allocations();
  int ends = 0;
  for (int i = 0; i < 2000; ++i) {
    vec.Step(actions.data(), obs.data(), final_obs.data(), results.data(), metrics.data(), final_frames.data());
    for (const StepResult& r : results) ends += r.terminated || r.truncated;
  }
  EXPECT_GT(ends, k);  // final frames were copied
  EXPECT_EQ(dtd3::testing::Allocations() - before, 0);
}

}  // namespace
}  // namespace dtd3::env
