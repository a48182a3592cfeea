#include "common/env/observation_names.h"

#include <gtest/gtest.h>

#include <set>

#include "common/env/types.h"
#include "common/env/uav_env.h"

namespace dtd3::env {
namespace {

TEST(ObservationNamesTest, EveryLayoutHasOneDistinctNamePerValueAtItsOffset) {
  for (auto layout :
       {config::EnvConfig::PAPER, config::EnvConfig::WITH_HEADING_AND_RADII, config::EnvConfig::EGOCENTRIC}) {
    config::EnvConfig env;
    env.set_observation(layout);
    const std::vector<std::string> names = ObservationNames(env);
    ASSERT_EQ(static_cast<int>(names.size()), ObservationDim(env)) << layout;
    EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size()) << layout;
    EXPECT_EQ(names[kObsGoalDist], "goal_dist");
    EXPECT_EQ(names[kObsDynamic + 2 * 4 + 1], "threat4_rel_y");
    EXPECT_EQ(names[kObsNearestVelAcc + 3], "nearest_threat_acc_y");
  }
  config::EnvConfig env;  // EGOCENTRIC, the default
  const std::vector<std::string> names = ObservationNames(env);
  EXPECT_EQ(names[kObsStaticRadius + 2], "static2_radius");
  EXPECT_EQ(names[kObsEgoVel], "ego_vel_x");
  EXPECT_EQ(names[kObsEgoStatic + kEgoStaticStride * 1 + 2], "ego_static1_proximity");
  EXPECT_EQ(names[kObsEgoDynamic + kEgoDynamicStride * 3 + 4], "ego_threat3_rel_vel_y");
  EXPECT_EQ(names.back(), "ego_threat4_rel_vel_y");
}

TEST(ObservationNamesTest, TheFusedBlockFollowsTheObservation) {
  config::EnvConfig env;
  const std::vector<std::string> names = PolicyStateNames(env, /*fused=*/true);
  ASSERT_EQ(names.size(), 72u + 15u);
  EXPECT_EQ(names[72], "threat0_future_x");
  EXPECT_EQ(names[72 + 9], "threat4_future_y");
  EXPECT_EQ(names[72 + 10], "threat0_future_confidence");
  EXPECT_EQ(PolicyStateNames(env, false).size(), 72u);
}

}  // namespace
}  // namespace dtd3::env
