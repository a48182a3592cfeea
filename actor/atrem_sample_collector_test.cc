#include "actor/atrem_sample_collector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/perception/pag_kf.h"

namespace dtd3::actor {
namespace {

config::Config Config(const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"perception.pag_kf=true", "perception.atrem=true", "env.max_steps=60"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/s3d5.textproto", sets);
}

// Flies K copies straight ahead at full thrust for `ticks` ticks; copies
// end episodes (collisions, the 60-step limit) and auto-reset.
struct Flight {
  env::VecEnv envs;
  std::vector<float> actions, obs, final_obs;
  std::vector<env::StepResult> results;
  Flight(const config::Config& c, int k) : envs(c.env(), k, 7) {
    actions.assign(2 * k, 0.0f);
    for (int i = 0; i < k; ++i) actions[2 * i] = 1.0f;
    obs.resize(static_cast<size_t>(k) * envs.obs_dim());
    final_obs = obs;
    results.resize(k);
    envs.Reset(obs.data());
  }
  void Step() { envs.Step(actions.data(), obs.data(), final_obs.data(), results.data(), nullptr); }
};

// With every sample kept, the collector sends exactly what one labeler per
// copy, restarted at each of that copy's episode starts, labels: the same
// inputs and targets, in tick order, none across an episode boundary.
TEST(AtremSampleCollectorTest, KeepsEveryLabelOfPerCopyLabelersRestartedPerEpisode) {
  const config::Config c = Config({"perception.online.sample_fraction=1"});
  const int k = 2;
  Flight flight(c, k);
  AtremSampleCollector collector(c, k, 3, 1 << 16);
  collector.Observe(flight.envs, nullptr);
  const auto shape = perception::AtremShape::FromConfig(c.perception(), c.env());
  std::vector<perception::AtremLabeler> reference;
  for (int i = 0; i < k; ++i) {
    reference.emplace_back(shape, perception::PagKfParams::FromConfig(c.perception().filter(), c.env()));
  }
  perception::AtremDataset expected;
  expected.input_floats = shape.input_floats();
  for (int i = 0; i < k; ++i) reference[i].Step(flight.envs.env(i).sensor(), flight.envs.env(i).threats(), &expected);
  int episode_ends = 0;
  for (int t = 0; t < 200; ++t) {
    flight.Step();
    collector.Observe(flight.envs, flight.results.data());
    for (int i = 0; i < k; ++i) {
      if (flight.results[i].terminated || flight.results[i].truncated) {
        reference[i].Reset();
        ++episode_ends;
      }
      reference[i].Step(flight.envs.env(i).sensor(), flight.envs.env(i).threats(), &expected);
    }
  }
  ASSERT_GE(episode_ends, 4) << "the flight must cross episode boundaries";
  ASSERT_GT(expected.size(), 500);
  EXPECT_EQ(collector.labelled(), expected.size());
  EXPECT_EQ(collector.kept(), expected.size());
  EXPECT_EQ(collector.dropped(), 0);
  std::vector<float> inputs, targets, baselines;
  ASSERT_EQ(collector.Take(1 << 20, &inputs, &targets, &baselines), expected.size());
  EXPECT_EQ(inputs, expected.inputs);
  EXPECT_EQ(targets, expected.target_m);
  EXPECT_EQ(baselines, expected.cv_m);
  EXPECT_EQ(collector.pending(), 0);
}

TEST(AtremSampleCollectorTest, KeepsTheConfiguredFractionAndCountsWhatItsRingDrops) {
  const config::Config c = Config({"perception.online.sample_fraction=0.25"});
  Flight flight(c, 4);
  AtremSampleCollector collector(c, 4, 3, 100);
  collector.Observe(flight.envs, nullptr);
  for (int t = 0; t < 300; ++t) {
    flight.Step();
    collector.Observe(flight.envs, flight.results.data());
  }
  const double n = static_cast<double>(collector.labelled());
  ASSERT_GT(n, 2000);
  // Binomial(n, 0.25): 5 standard deviations.
  EXPECT_NEAR(collector.kept(), 0.25 * n, 5 * std::sqrt(n * 0.25 * 0.75));
  EXPECT_EQ(collector.pending(), 100);
  EXPECT_EQ(collector.dropped(), collector.kept() - 100);
  std::vector<float> inputs, targets, baselines;
  EXPECT_EQ(collector.Take(30, &inputs, &targets, &baselines), 30);
  EXPECT_EQ(inputs.size(), static_cast<size_t>(30 * collector.input_floats()));
  EXPECT_EQ(targets.size(), 60u);
  EXPECT_EQ(collector.pending(), 70);
}

}  // namespace
}  // namespace dtd3::actor
