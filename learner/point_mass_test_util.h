// The toy continuous task every agent's test learns (test-only header): a
// 2-D point mass p' = clip(p + 0.25 a, -2, 2), reward -|p'|, 12 steps per
// episode ending by time limit (terminated stays 0, so every step is
// bootstrapped). Optimal: head for the origin at full speed, then hover.
#ifndef DTD3_LEARNER_POINT_MASS_TEST_UTIL_H_
#define DTD3_LEARNER_POINT_MASS_TEST_UTIL_H_

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "learner/agent.h"
#include "learner/test_util.h"

namespace dtd3::learner::testing {

struct PointMass {
  static constexpr int kSteps = 12;
  float x = 0, y = 0;
  int t = 0;
  void Reset(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    x = u(rng);
    y = u(rng);
    t = 0;
  }
  float Step(const float* a) {
    x = std::clamp(x + 0.25f * a[0], -2.0f, 2.0f);
    y = std::clamp(y + 0.25f * a[1], -2.0f, 2.0f);
    ++t;
    return -std::hypot(x, y);
  }
  bool truncated() const { return t >= kSteps; }
};

// Mean distance to the origin after a full episode of the deterministic policy.
inline float EvaluateFinalDistance(const Agent& agent) {
  std::mt19937 rng(12345);
  float total = 0;
  const int episodes = 50;
  for (int e = 0; e < episodes; ++e) {
    PointMass env;
    env.Reset(rng);
    while (!env.truncated()) {
      float obs[2] = {env.x, env.y}, a[2];
      agent.Act(obs, 1, a);
      env.Step(a);
    }
    total += std::hypot(env.x, env.y);
  }
  return total / episodes;
}

// Online training on the point mass: `warmup` uniform random steps, then
// `act(state, action, rng)` (the agent's exploring policy), one Update of a
// uniformly sampled batch of 64 per env step after the warm-up. Calls
// `on_update(stats)` after every update.
template <typename Act, typename OnUpdate>
void TrainOnPointMassWith(Agent* agent, int steps, int warmup, uint32_t seed, const Act& act,
                          const OnUpdate& on_update) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  struct Transition {
    float s[2], a[2], r, s2[2];
  };
  std::vector<Transition> replay;
  PointMass env;
  env.Reset(rng);
  const int kBatch = 64;
  OwnedBatch batch = RandomBatch(kBatch, 2, 2, 0);
  for (int step = 0; step < steps; ++step) {
    Transition tr{{env.x, env.y}, {0, 0}, 0, {0, 0}};
    if (step < warmup) {
      tr.a[0] = uniform(rng);
      tr.a[1] = uniform(rng);
    } else {
      act(tr.s, tr.a, rng);
    }
    tr.r = env.Step(tr.a);
    tr.s2[0] = env.x;
    tr.s2[1] = env.y;
    replay.push_back(tr);
    if (env.truncated()) env.Reset(rng);
    if (step < warmup) continue;
    std::uniform_int_distribution<size_t> pick(0, replay.size() - 1);
    for (int i = 0; i < kBatch; ++i) {
      const Transition& t = replay[pick(rng)];
      std::copy(t.s, t.s + 2, &batch.obs[2 * i]);
      std::copy(t.a, t.a + 2, &batch.act[2 * i]);
      std::copy(t.s2, t.s2 + 2, &batch.next_obs[2 * i]);
      batch.reward[i] = t.r;
    }
    on_update(agent->Update(batch.view()));
  }
}

// The deterministic policy plus N(0, `noise`) exploration (TD3, DDPG).
template <typename OnUpdate>
void TrainOnPointMass(Agent* agent, int steps, int warmup, float noise, uint32_t seed, const OnUpdate& on_update) {
  std::normal_distribution<float> explore(0.0f, noise);
  TrainOnPointMassWith(
      agent, steps, warmup, seed,
      [&](const float* s, float* a, std::mt19937& rng) {
        agent->Act(s, 1, a);
        for (int k = 0; k < 2; ++k) a[k] = std::clamp(a[k] + explore(rng), -1.0f, 1.0f);
      },
      on_update);
}

inline void TrainOnPointMass(Agent* agent, int steps, int warmup, float noise, uint32_t seed) {
  TrainOnPointMass(agent, steps, warmup, noise, seed, [](const UpdateStats&) {});
}

}  // namespace dtd3::learner::testing

#endif  // DTD3_LEARNER_POINT_MASS_TEST_UTIL_H_
