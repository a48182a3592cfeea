// Small factories shared by the learner tests (test-only header).
#ifndef DTD3_LEARNER_TEST_UTIL_H_
#define DTD3_LEARNER_TEST_UTIL_H_

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "idl/config.pb.h"
#include "learner/agent.h"

namespace dtd3::learner::testing {

// Small networks so tests stay fast; everything else is the schema default
// unless a test overrides it.
inline config::AgentConfig SmallConfig(int hidden = 32, uint64_t seed = 1) {
  config::AgentConfig c;
  c.set_kind(config::AgentConfig::TD3);
  c.set_hidden(hidden);
  c.set_seed(seed);
  // Exact-value tests compare raw-state arithmetic; normalisation has its own tests.
  c.set_obs_norm(false);
  c.set_n_step(1);          // one-step targets: y = r + gamma (1 - d) min Q'
  c.set_reward_scale(1.0);  // raw rewards; the scale has its own test
  c.set_cost_scale(1.0);    // raw costs, likewise
  return c;
}

// Owns the arrays a Batch points into.
struct OwnedBatch {
  int size = 0, obs_dim = 0, act_dim = 0;
  std::vector<float> obs, act, reward, cost, next_obs, terminated, is_weights;
  std::vector<float> expert;  // [size * act_dim] teacher actions (NaN rows: unlabelled); empty: none

  Batch view(bool with_weights = true) const {
    Batch b;
    b.size = size;
    b.obs_dim = obs_dim;
    b.act_dim = act_dim;
    b.obs = obs.data();
    b.act = act.data();
    b.reward = reward.data();
    b.cost = cost.data();
    b.next_obs = next_obs.data();
    b.terminated = terminated.data();
    b.is_weights = with_weights ? is_weights.data() : nullptr;
    b.expert_act = expert.empty() ? nullptr : expert.data();
    return b;
  }
};

// Gaussian observations, uniform actions in [-1, 1], Gaussian rewards,
// terminated = 0, weights = 1.
inline OwnedBatch RandomBatch(int size, int obs_dim, int act_dim, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  OwnedBatch b;
  b.size = size;
  b.obs_dim = obs_dim;
  b.act_dim = act_dim;
  b.obs.resize(size * obs_dim);
  b.next_obs.resize(size * obs_dim);
  b.act.resize(size * act_dim);
  b.reward.resize(size);
  for (float& x : b.obs) x = normal(rng);
  for (float& x : b.next_obs) x = normal(rng);
  for (float& x : b.act) x = uniform(rng);
  for (float& x : b.reward) x = normal(rng);
  b.cost.assign(size, 0.0f);
  b.terminated.assign(size, 0.0f);
  b.is_weights.assign(size, 1.0f);
  return b;
}

// The value of metric `name` in `s` (a test failure and NaN when absent).
inline double MetricValue(const UpdateStats& s, const char* name) {
  const double* v = s.metrics.Find(name);
  EXPECT_NE(v, nullptr) << "no metric " << name;
  return v ? *v : std::nan("");
}

// A fresh directory for the running test (tests may run in parallel under
// ctest), removed when the test passes and kept for diagnosis when it fails.
class ScopedTestDir {
 public:
  explicit ScopedTestDir(const std::string& prefix = "dtd3_learner_") {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = (std::filesystem::path(::testing::TempDir()) / (prefix + info->name() + "_" + std::to_string(::getpid())))
                .string();
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScopedTestDir() {
    std::error_code ignored;
    if (!::testing::Test::HasFailure()) std::filesystem::remove_all(path_, ignored);
  }
  ScopedTestDir(const ScopedTestDir&) = delete;
  ScopedTestDir& operator=(const ScopedTestDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace dtd3::learner::testing

#endif  // DTD3_LEARNER_TEST_UTIL_H_
