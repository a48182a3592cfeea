#include "common/env/vec_env.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "common/env/rng.h"

namespace dtd3::env {
namespace {

constexpr int kEnvs = 4;

struct Trace {
  std::vector<float> obs, rewards;
  std::vector<int> outcomes;
  int finished = 0;
};

Trace RunVec(const config::EnvConfig& config, uint64_t seed, int ticks) {
  VecEnv vec(config, kEnvs, seed);
  std::vector<float> obs(kEnvs * kObsDim), final_obs(kEnvs * kObsDim), actions(kEnvs * kActDim);
  std::vector<StepResult> results(kEnvs);
  std::vector<EpisodeMetrics> metrics(kEnvs);
  Rng rng(4);
  Trace t;
  vec.Reset(obs.data());
  for (int k = 0; k < ticks; ++k) {
    for (float& a : actions) a = static_cast<float>(rng.Uniform(-0.2, 1.0));
    vec.Step(actions.data(), obs.data(), final_obs.data(), results.data(), metrics.data());
    t.obs.insert(t.obs.end(), obs.begin(), obs.end());
    for (const StepResult& r : results) {
      t.rewards.push_back(r.reward);
      t.outcomes.push_back(static_cast<int>(r.outcome));
      t.finished += r.terminated || r.truncated;
    }
  }
  return t;
}

TEST(VecEnvTest, ReproducibleFromItsSeed) {
  config::EnvConfig config;
  config.set_observation(config::EnvConfig::PAPER);  // rows of kObsDim
  const Trace a = RunVec(config, 10, 600), b = RunVec(config, 10, 600), c = RunVec(config, 11, 600);
  EXPECT_GT(a.finished, kEnvs);  // auto-reset happened
  ASSERT_EQ(a.obs.size(), b.obs.size());
  EXPECT_EQ(std::memcmp(a.obs.data(), b.obs.data(), a.obs.size() * sizeof(float)), 0);
  EXPECT_EQ(a.rewards, b.rewards);
  EXPECT_EQ(a.outcomes, b.outcomes);
  EXPECT_NE(std::memcmp(a.obs.data(), c.obs.data(), a.obs.size() * sizeof(float)), 0);
}

// Copy i of the vector behaves exactly like a lone UavEnv reset with
// MixSeed(seed, i, episode) and given the same actions; on an episode end the
// final observation and metrics are handed back and the next episode starts.
TEST(VecEnvTest, CopiesMatchALoneEnvAndAutoReset) {
  config::EnvConfig config;
  config.set_observation(config::EnvConfig::PAPER);  // rows of kObsDim
  const uint64_t seed = 99;
  VecEnv vec(config, kEnvs, seed);
  std::vector<float> obs(kEnvs * kObsDim), final_obs(kEnvs * kObsDim), actions(kEnvs * kActDim);
  std::vector<StepResult> results(kEnvs);
  std::vector<EpisodeMetrics> metrics(kEnvs);
  std::vector<SensorFrame> final_frames(kEnvs);
  vec.Reset(obs.data());

  const int copy = 2;
  UavEnv lone(config);
  float lone_obs[kObsDim];
  uint64_t episode = 0;
  lone.Reset(MixSeed(seed, copy, episode), lone_obs);
  ASSERT_EQ(std::memcmp(lone_obs, &obs[copy * kObsDim], sizeof(lone_obs)), 0);

  Rng rng(8);
  int ends = 0;
  for (int k = 0; k < 2000 && ends < 3; ++k) {
    for (float& a : actions) a = static_cast<float>(rng.Uniform(-0.2, 1.0));
    vec.Step(actions.data(), obs.data(), final_obs.data(), results.data(), metrics.data(), final_frames.data());
    const StepResult r = lone.Step(&actions[copy * kActDim], lone_obs);
    EXPECT_EQ(r.reward, results[copy].reward);
    EXPECT_EQ(r.outcome, results[copy].outcome);
    if (lone.done()) {
      ++ends;
      EXPECT_EQ(std::memcmp(lone_obs, &final_obs[copy * kObsDim], sizeof(lone_obs)), 0);
      EXPECT_EQ(metrics[copy].steps, lone.metrics().steps);
      EXPECT_EQ(metrics[copy].episode_return, lone.metrics().episode_return);
      EXPECT_EQ(vec.episode_index(copy), episode + 1);
      // The final frame is the one the final observation was built from.
      const SensorFrame& f = final_frames[copy];
      ASSERT_EQ(f.tracks.size(), lone.sensor().tracks.size());
      for (size_t j = 0; j < f.tracks.size(); ++j) {
        EXPECT_EQ(f.tracks[j].track_id, lone.sensor().tracks[j].track_id);
        EXPECT_EQ(f.tracks[j].pos.x, lone.sensor().tracks[j].pos.x);
        EXPECT_EQ(f.tracks[j].pos.y, lone.sensor().tracks[j].pos.y);
      }
      EXPECT_EQ(f.uav_pos.x, lone.sensor().uav_pos.x);
      EXPECT_EQ(f.static_pos.size(), lone.sensor().static_pos.size());
      lone.Reset(MixSeed(seed, copy, ++episode), lone_obs);
    }
    ASSERT_EQ(std::memcmp(lone_obs, &obs[copy * kObsDim], sizeof(lone_obs)), 0) << k;
    EXPECT_EQ(vec.env(copy).sensor().uav_pos.x, lone.sensor().uav_pos.x);  // the frame of the row
    EXPECT_FALSE(vec.env(copy).done());
  }
  EXPECT_EQ(ends, 3);
}

// A copy reset from an explicit seed plays the episode a lone UavEnv plays
// from that seed, and the other copies are left as they were.
TEST(VecEnvTest, ResetCopyPlaysTheEpisodeOfItsSeed) {
  config::EnvConfig config;
  config.set_observation(config::EnvConfig::PAPER);
  VecEnv vec(config, 2, 5);
  std::vector<float> obs(2 * kObsDim), before(2 * kObsDim), lone_obs(kObsDim);
  vec.Reset(obs.data());
  before = obs;
  const uint64_t seed = MixSeed(77, 3);
  vec.ResetCopy(1, seed, obs.data() + kObsDim);
  UavEnv lone(config);
  lone.Reset(seed, lone_obs.data());
  EXPECT_EQ(std::memcmp(obs.data() + kObsDim, lone_obs.data(), kObsDim * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(obs.data(), before.data(), kObsDim * sizeof(float)), 0);  // copy 0 untouched
  EXPECT_NE(std::memcmp(obs.data() + kObsDim, before.data() + kObsDim, kObsDim * sizeof(float)), 0);
  EXPECT_EQ(vec.episode_index(1), 1u);
  const float actions[2 * kActDim] = {0.5f, 0.1f, 0.5f, 0.1f};
  std::vector<StepResult> results(2);
  vec.Step(actions, obs.data(), nullptr, results.data(), nullptr);
  const StepResult lone_result = lone.Step(actions, lone_obs.data());
  EXPECT_EQ(results[1].reward, lone_result.reward);
  EXPECT_EQ(std::memcmp(obs.data() + kObsDim, lone_obs.data(), kObsDim * sizeof(float)), 0);
}

TEST(VecEnvTest, MixSeedSpreadsNeighbouringInputs) {
  EXPECT_NE(MixSeed(1, 0), MixSeed(1, 1));
  EXPECT_NE(MixSeed(1, 0), MixSeed(0, 1));
  EXPECT_NE(MixSeed(0, 0, 1), MixSeed(0, 1, 0));
  EXPECT_EQ(MixSeed(5, 6, 7), MixSeed(MixSeed(5, 6), 7));
  // Neighbouring inputs differ in about half of the 64 bits.
  int bits = 0;
  for (uint64_t i = 0; i < 64; ++i) bits += __builtin_popcountll(MixSeed(3, i) ^ MixSeed(3, i + 1));
  EXPECT_NEAR(bits / 64.0, 32.0, 3.0);
}

}  // namespace
}  // namespace dtd3::env
