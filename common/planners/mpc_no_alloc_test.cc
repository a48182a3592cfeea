// Checks that MpcPlanner::Act allocates nothing per call once every copy has
// been seen, by counting every global operator new of this test binary.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/env/uav_env.h"
#include "common/planners/mpc_planner.h"
#include "common/util/alloc_counter_test_util.h"

namespace dtd3::planners {
namespace {

void ExpectNoAllocation(MpcPlanner::Mode mode, const std::string& layout) {
  const config::Config c = config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/s3d5.textproto",
                                              {"env.observation=" + layout});
  const int d = env::ObservationDim(c.env());
  constexpr int k = 3;
  std::vector<env::UavEnv> envs(k, env::UavEnv(c.env()));
  MpcPlanner mpc(c.env(), c.mpc(), mode);
  mpc.AttachGroundTruth(envs.data(), k);
  std::vector<float> obs(k * d), actions(k * env::kActDim);
  const int copies[k] = {2, 0, 1};  // any order
  uint64_t episode = 0;
  for (int i = 0; i < k; ++i) {
    envs[i].Reset(++episode, obs.data() + i * d);
    mpc.BeginEpisode(i);
  }
  std::vector<float> batch(k * d);
  auto tick = [&] {
    for (int j = 0; j < k; ++j) {
      std::copy_n(obs.data() + copies[j] * d, d, batch.data() + j * d);
    }
    mpc.ActCopies(batch.data(), copies, k, actions.data());
    for (int j = 0; j < k; ++j) {
      const int i = copies[j];
      envs[i].Step(actions.data() + j * env::kActDim, obs.data() + i * d);
      if (envs[i].done()) {
        envs[i].Reset(++episode, obs.data() + i * d);
        mpc.BeginEpisode(i);
      }
    }
  };
  tick();  // warm-up: every copy seen
  const long before = dtd3::testing::Allocations();
  for (int t = 0; t < 300; ++t) tick();
  EXPECT_EQ(dtd3::testing::Allocations() - before, 0);
  EXPECT_GT(episode, static_cast<uint64_t>(k));  // resets happened on the way
}

TEST(MpcNoAllocTest, ActDoesNotAllocateAfterWarmUp) {
  ExpectNoAllocation(MpcPlanner::Mode::kObservation, "PAPER");
  ExpectNoAllocation(MpcPlanner::Mode::kObservation, "WITH_HEADING_AND_RADII");
}

TEST(MpcNoAllocTest, OracleActDoesNotAllocateAfterWarmUp) { ExpectNoAllocation(MpcPlanner::Mode::kOracle, "PAPER"); }

}  // namespace
}  // namespace dtd3::planners
