// The filter bank and fusion allocate nothing per step once warmed up.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/env/vec_env.h"
#include "common/perception/fusion.h"
#include "common/perception/perception_pipeline.h"
#include "common/perception/perception_test_util.h"
#include "common/perception/track_bank.h"
#include "common/perception/vec_env_pipeline_driver.h"
#include "common/util/alloc_counter_test_util.h"

namespace dtd3::perception {
namespace {

TEST(PerceptionNoAllocTest, TrackBankStepAndFusionDoNotAllocate) {
  const config::Config c = testing::S3d5Config();
  const PagKfParams params = PagKfParams::FromConfig(c.perception().filter(), c.env());
  const FusionParams fusion = FusionParams::FromConfig(c.perception().fusion());
  constexpr int k = 8;
  std::vector<env::UavEnv> envs(k, env::UavEnv(c.env()));
  std::vector<TrackBank> banks(k, TrackBank(params));
  std::vector<float> obs(env::kMaxObsDim);
  for (int i = 0; i < k; ++i) envs[i].Reset(100 + i, obs.data());
  uint64_t seed = 1000;
  double sink = 0.0;
  const float action[2] = {1.0f, 0.3f};
  long before = 0;
  for (int step = 0; step < 3000; ++step) {
    if (step == 100) before = dtd3::testing::Allocations();  // after warm-up
    for (int i = 0; i < k; ++i) {
      envs[i].Step(action, obs.data());
      if (envs[i].done()) {
        envs[i].Reset(++seed, obs.data());
        banks[i].Reset();
      }
      banks[i].Step(envs[i].sensor().tracks);
      for (int s = 0; s < banks[i].size(); ++s) {
        const PagKalmanFilter& f = banks[i].filter(s);
        sink += FusePrediction(f, f.position(), 0.7, fusion).fused.x;
        sink += FilterExtrapolation(f, fusion).confidence;
      }
    }
  }
  EXPECT_EQ(dtd3::testing::Allocations() - before, 0);
  EXPECT_GT(seed, 1000u + k);  // episodes ended and restarted
  EXPECT_TRUE(std::isfinite(sink));
}

// The pipeline driven as the rollout worker drives it: every copy each tick
// (final frames for ended episodes), then the restarted copies as starts.
TEST(PerceptionNoAllocTest, PipelineProcessDoesNotAllocateAfterWarmUp) {
  const config::Config c = testing::S3d5Config({"perception.pag_kf=true"});
  constexpr int k = 8;
  env::VecEnv vec(c.env(), k, 5);
  PerceptionPipeline pipeline(c, k);
  const testing::DriveResult r =
      testing::DriveAsTheRolloutWorker(&vec, &pipeline, 3000, [] { return dtd3::testing::Allocations(); });
  EXPECT_EQ(r.allocations, 0);
  EXPECT_GT(r.restarts, k);  // episodes ended and restarted
  EXPECT_TRUE(std::isfinite(r.sink));
}

}  // namespace
}  // namespace dtd3::perception
