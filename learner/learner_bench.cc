#include "learner/learner_bench.h"

#include <chrono>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/nn/policy.h"
#include "idl/config.pb.h"
#include "learner/agent.h"

namespace dtd3::learner {
namespace {

constexpr int kActDim = 2;  // the UAV's action (common/env/types.h kActDim)

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

void PrintLine(std::ostream& out, const char* metric, double value, const char* unit, int batch, int obs_dim,
               int threads) {
  char line[256];
  std::snprintf(line, sizeof(line),
                "{\"bench\":\"learner\",\"metric\":\"%s\",\"value\":%.1f,\"unit\":\"%s\","
                "\"batch\":%d,\"obs\":%d,\"threads\":%d}",
                metric, value, unit, batch, obs_dim, threads);
  out << line << std::endl;
}

}  // namespace

void RunLearnerBench(std::ostream& out, int obs_dim, int batch, int threads) {
  if (obs_dim < 1 || batch < 1 || threads < 1) {
    throw std::invalid_argument("learner bench: obs (" + std::to_string(obs_dim) + "), batch (" +
                                std::to_string(batch) + ") and threads (" + std::to_string(threads) + ") must be >= 1");
  }
  nn::SetTorchThreads(threads);
  std::mt19937 rng(0);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  auto fill = [&](std::vector<float>* v, auto& dist) {
    for (float& x : *v) x = dist(rng);
  };

  // TD3 updates: the anchor's setup (one fixed batch, terminated = 0).
  const config::AgentConfig config;  // schema defaults: TD3, 256, Adam 1e-4, delay 2
  std::unique_ptr<Agent> agent = MakeAgent(config, obs_dim, kActDim);
  std::vector<float> obs(batch * obs_dim), next_obs(batch * obs_dim), act(batch * kActDim), reward(batch),
      cost(batch, 0.0f), terminated(batch, 0.0f);
  fill(&obs, normal);
  fill(&next_obs, normal);
  fill(&act, uniform);
  fill(&reward, normal);
  Batch b;
  b.size = batch;
  b.obs_dim = obs_dim;
  b.act_dim = kActDim;
  b.obs = obs.data();
  b.act = act.data();
  b.reward = reward.data();
  b.cost = cost.data();
  b.next_obs = next_obs.data();
  b.terminated = terminated.data();
  for (int i = 0; i < 50; ++i) agent->Update(b);
  const int updates = 1000;
  auto start = Clock::now();
  for (int i = 0; i < updates; ++i) agent->Update(b);
  PrintLine(out, "td3_updates_per_s", updates / Seconds(start), "updates/s", batch, obs_dim, threads);

  // Actor-side batched forward (one call per tick over all env copies).
  nn::PolicyNetwork policy(obs_dim, kActDim, config.hidden());
  for (int forward_batch : {16, 64}) {
    std::vector<float> x(forward_batch * obs_dim), a(forward_batch * kActDim);
    fill(&x, normal);
    for (int i = 0; i < 100; ++i) policy.Forward(x.data(), forward_batch, a.data());
    int calls = 0;
    start = Clock::now();
    do {
      for (int i = 0; i < 200; ++i) policy.Forward(x.data(), forward_batch, a.data());
      calls += 200;
    } while (Seconds(start) < 1.0);
    PrintLine(out, "policy_forwards_per_s", calls / Seconds(start), "forwards/s", forward_batch, obs_dim, threads);
  }
}

}  // namespace dtd3::learner
