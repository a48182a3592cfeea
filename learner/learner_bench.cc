#include "learner/learner_bench.h"

#include <time.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/nn/policy.h"
#include "idl/config.pb.h"
#include "learner/agent.h"
#include "learner/agent_factory.h"

namespace dtd3::learner {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Matrix-product FLOPs of an MLP in -> h -> h -> out over B rows (see
// UpdateFlops): one "pass" is 2 B (in h + h h + h out).
struct MlpShape {
  double in, h, out;
  double Forward(double b) const { return 2 * b * (in * h + h * h + h * out); }
  double WeightGrad(double b) const { return Forward(b); }
  // Gradient w.r.t. each layer's input; the first layer's only if the
  // network's input itself needs a gradient.
  double InputGrad(double b, bool through_first_layer) const {
    return 2 * b * (h * h + h * out + (through_first_layer ? in * h : 0));
  }
  // A trained network whose input needs no gradient: forward, weight
  // gradients, input gradients of layers 2 and 3.
  double Trained(double b) const { return Forward(b) + WeightGrad(b) + InputGrad(b, false); }
  // A frozen network differentiated w.r.t. its input (the actor step's Q).
  double Frozen(double b) const { return Forward(b) + InputGrad(b, true); }
};

}  // namespace

UpdateTiming TimeAgentUpdates(const config::AgentConfig& config, int obs_dim, int batch, int warmup, int updates,
                              bool is_weights, double teacher_fraction) {
  if (batch < 1 || updates < 1 || warmup < 0) {
    throw std::invalid_argument("TimeAgentUpdates: batch (" + std::to_string(batch) + ") and updates (" +
                                std::to_string(updates) + ") must be >= 1, warmup (" + std::to_string(warmup) +
                                ") >= 0");
  }
  std::unique_ptr<Agent> agent = MakeAgent(config, obs_dim, kBenchActDim);
  std::mt19937 rng(0);
  auto fill = [&rng](std::vector<float>* v, auto dist) {
    for (float& x : *v) x = dist(rng);
  };
  const size_t n = static_cast<size_t>(batch);
  std::vector<float> obs(n * obs_dim), next_obs(n * obs_dim), act(n * kBenchActDim), reward(n), cost(n),
      terminated(n, 0.0f), weights(n);
  fill(&obs, std::normal_distribution<float>(0.0f, 1.0f));
  fill(&next_obs, std::normal_distribution<float>(0.0f, 1.0f));
  fill(&act, std::uniform_real_distribution<float>(-1.0f, 1.0f));
  fill(&reward, std::normal_distribution<float>(0.0f, 1.0f));
  fill(&cost, std::uniform_real_distribution<float>(0.0f, 1.0f));
  fill(&weights, std::uniform_real_distribution<float>(0.1f, 1.0f));
  std::vector<float> expert(n * kBenchActDim, std::numeric_limits<float>::quiet_NaN());
  const size_t labelled = static_cast<size_t>(std::lround(std::clamp(teacher_fraction, 0.0, 1.0) * batch));
  std::uniform_real_distribution<float> teacher(-1.0f, 1.0f);
  for (size_t i = 0; i < labelled * kBenchActDim; ++i) expert[i] = teacher(rng);
  Batch b;
  b.size = batch;
  b.obs_dim = obs_dim;
  b.act_dim = kBenchActDim;
  b.obs = obs.data();
  b.act = act.data();
  b.reward = reward.data();
  b.cost = cost.data();
  b.next_obs = next_obs.data();
  b.terminated = terminated.data();
  b.is_weights = is_weights ? weights.data() : nullptr;
  b.expert_act = labelled > 0 ? expert.data() : nullptr;
  for (int i = 0; i < warmup; ++i) agent->Update(b);
  const double cpu_start = ProcessCpuSeconds();
  const auto start = Clock::now();
  for (int i = 0; i < updates; ++i) agent->Update(b);
  UpdateTiming t;
  t.seconds = Seconds(start);
  t.updates = updates;
  t.updates_per_s = updates / t.seconds;
  t.cpu_updates_per_s = updates / (ProcessCpuSeconds() - cpu_start);
  return t;
}

Gflops SgemmGflops(int m, int k, int n, double seconds) {
  if (m < 1 || k < 1 || n < 1) throw std::invalid_argument("SgemmGflops: dimensions must be >= 1");
  c10::InferenceMode inference;
  torch::manual_seed(0);
  const torch::Tensor a = torch::randn({m, k});
  const torch::Tensor b = torch::randn({k, n});
  torch::Tensor c = torch::empty({m, n});
  for (int i = 0; i < 20; ++i) torch::mm_out(c, a, b);
  int64_t calls = 0;
  const double cpu_start = ProcessCpuSeconds();
  const auto start = Clock::now();
  do {
    for (int i = 0; i < 50; ++i) torch::mm_out(c, a, b);
    calls += 50;
  } while (Seconds(start) < seconds);
  const double elapsed = Seconds(start), cpu = ProcessCpuSeconds() - cpu_start;
  const double flops = 2.0 * m * k * n * static_cast<double>(calls);
  return Gflops{flops / elapsed / 1e9, flops / cpu / 1e9};
}

double PolicyForwardsPerSecond(int obs_dim, int hidden, int batch, double seconds) {
  nn::PolicyNetwork policy(obs_dim, kBenchActDim, hidden);
  std::mt19937 rng(0);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<float> x(static_cast<size_t>(batch) * obs_dim), a(static_cast<size_t>(batch) * kBenchActDim);
  for (float& v : x) v = normal(rng);
  for (int i = 0; i < 100; ++i) policy.Forward(x.data(), batch, a.data());
  int64_t calls = 0;
  const auto start = Clock::now();
  do {
    for (int i = 0; i < 200; ++i) policy.Forward(x.data(), batch, a.data());
    calls += 200;
  } while (Seconds(start) < seconds);
  return static_cast<double>(calls) / Seconds(start);
}

std::optional<FlopCount> UpdateFlops(const config::AgentConfig& config, int obs_dim, int act_dim, int batch) {
  // The model counts MLP layers; the set encoder's per-entity layers are not in it.
  if (config.network() != config::AgentConfig::MLP) return std::nullopt;
  const double b = batch, o = obs_dim, a = act_dim, h = config.hidden();
  const double delay = config.policy_delay() > 0 ? config.policy_delay() : 1;
  FlopCount f;
  switch (config.kind()) {
    case config::AgentConfig::TD3:
    case config::AgentConfig::ITD3:
    case config::AgentConfig::DYNAMIC_TD3: {
      // learner/td3_core.cc, td3_agent.cc, dynamic_td3_agent.cc: the
      // constrained agent's critics have a task and a cost head.
      const bool two_heads = config.kind() == config::AgentConfig::DYNAMIC_TD3 && config.safe_decision();
      const MlpShape actor{o, h, a}, critic{o + a, h, two_heads ? 2.0 : 1.0};
      f.per_update = actor.Forward(b)                          // target actor on s'
                     + 2 * critic.Forward(b)                   // twin target critics
                     + 2 * critic.Trained(b)                   // twin online critics
                     + (actor.Trained(b) + critic.Frozen(b)) / delay;  // actor step through Q1
      f.basis = "implementation";
      return f;
    }
    case config::AgentConfig::DDPG: {
      // One critic and its target, deterministic actor stepped every update.
      const MlpShape actor{o, h, a}, critic{o + a, h, 1};
      f.per_update = actor.Forward(b) + critic.Forward(b) + critic.Trained(b) + actor.Trained(b) + critic.Frozen(b);
      f.basis = "assumed";
      return f;
    }
    case config::AgentConfig::SAC: {
      // Gaussian actor (mean and log-std heads), no target actor: the online
      // actor samples a' on s'; twin critics with targets; the actor step
      // every update through min(Q1, Q2).
      const MlpShape actor{o, h, 2 * a}, critic{o + a, h, 1};
      f.per_update = actor.Forward(b) + 2 * critic.Forward(b) + 2 * critic.Trained(b) + actor.Trained(b) +
                     2 * critic.Frozen(b);
      f.basis = "assumed";
      return f;
    }
    case config::AgentConfig::TD3_EE:
      break;
  }
  return std::nullopt;
}

}  // namespace dtd3::learner
