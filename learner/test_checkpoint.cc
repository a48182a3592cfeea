#include "learner/test_checkpoint.h"

#include <algorithm>

#include "common/config/policy_input.h"
#include "common/env/rng.h"
#include "common/env/vec_env.h"
#include "common/policy/state_dim.h"
#include "learner/agent_factory.h"

namespace dtd3::learner {

util::Status WriteTestCheckpoint(const std::string& dir, const config::Config& cfg, int updates,
                                 std::vector<float>* probe_obs) {
  constexpr int kBatch = kTestCheckpointBatch;
  const int state_dim = policy::PolicyStateDim(cfg), obs_dim = env::ObservationDim(cfg.env());
  auto agent = MakeAgent(cfg.agent(), state_dim, env::kActDim);
  env::VecEnv vec(cfg.env(), kBatch, cfg.agent().seed());
  std::vector<float> obs(kBatch * obs_dim), next(kBatch * obs_dim), act(kBatch * env::kActDim);
  std::vector<float> state(kBatch * state_dim, 0.0f), next_state(kBatch * state_dim, 0.0f);
  std::vector<float> reward(kBatch), cost(kBatch), terminated(kBatch);
  std::vector<env::StepResult> results(kBatch);
  env::Rng rng(cfg.agent().seed());
  vec.Reset(obs.data());
  for (int u = 0; u < updates; ++u) {
    for (float& a : act) a = static_cast<float>(rng.Uniform(-1.0, 1.0));
    vec.Step(act.data(), next.data(), nullptr, results.data(), nullptr);
    for (int i = 0; i < kBatch; ++i) {
      std::copy(obs.begin() + i * obs_dim, obs.begin() + (i + 1) * obs_dim, state.begin() + i * state_dim);
      std::copy(next.begin() + i * obs_dim, next.begin() + (i + 1) * obs_dim, next_state.begin() + i * state_dim);
      reward[i] = results[i].reward;
      cost[i] = results[i].cost;
      terminated[i] = results[i].terminated ? 1.0f : 0.0f;
    }
    Batch batch;
    batch.size = kBatch;
    batch.obs_dim = state_dim;
    batch.act_dim = env::kActDim;
    batch.obs = state.data();
    batch.act = act.data();
    batch.reward = reward.data();
    batch.cost = cost.data();
    batch.next_obs = next_state.data();
    batch.terminated = terminated.data();
    agent->Update(batch);
    obs.swap(next);
  }
  if (probe_obs != nullptr) *probe_obs = obs;
  if (util::Status st = agent->Save(dir); !st.ok()) return st;
  return config::WritePolicyInput(dir, cfg);
}

}  // namespace dtd3::learner
