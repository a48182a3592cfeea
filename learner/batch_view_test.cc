#include "learner/batch_view.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace dtd3::learner {
namespace {

// A batch of n transitions whose every float is its own offset in `data`,
// so a view pointing at the wrong block shows at once.
struct WireBatch {
  std::vector<float> data;
  std::vector<uint8_t> flags;
};

WireBatch Numbered(const dds::TransitionLayout& layout, size_t n) {
  WireBatch b;
  b.data.resize(n * layout.floats_per_item());
  for (size_t i = 0; i < b.data.size(); ++i) b.data[i] = static_cast<float>(i);
  b.flags.assign(n * dds::TransitionLayout::kFlagsPerItem, 0);
  return b;
}

TEST(BatchViewTest, PointsEachFieldAtItsBlockAndTurnsTerminatedIntoFloats) {
  dds::TransitionLayout layout;
  layout.obs_dim = 3;
  layout.act_dim = 2;
  const size_t n = 4;
  WireBatch b = Numbered(layout, n);
  b.flags[layout.terminated(n) + 2] = 1;
  b.flags[layout.truncated(n) + 1] = 1;  // bootstrapped: not a terminal
  const std::vector<float> is_weights = {1, 0.5f, 0.25f, 1};
  BatchView view;
  const Batch batch = view.Of(layout, b.data.data(), b.flags.data(), is_weights.data(), n);
  EXPECT_EQ(batch.size, 4);
  EXPECT_EQ(batch.obs_dim, 3);
  EXPECT_EQ(batch.act_dim, 2);
  // Blocks in list order: obs 4x3, action 4x2, reward 4, cost 4, next_obs 4x3.
  EXPECT_EQ(batch.obs[0], 0.0f);
  EXPECT_EQ(batch.act[0], 12.0f);
  EXPECT_EQ(batch.reward[0], 20.0f);
  EXPECT_EQ(batch.cost[0], 24.0f);
  EXPECT_EQ(batch.next_obs[0], 28.0f);
  EXPECT_EQ(batch.next_obs[11], 39.0f);
  EXPECT_EQ(std::vector<float>(batch.terminated, batch.terminated + n), (std::vector<float>{0, 0, 1, 0}));
  EXPECT_EQ(batch.is_weights, is_weights.data());
  EXPECT_EQ(batch.expert_act, nullptr);
}

TEST(BatchViewTest, SplitsTheTeacherBlockIntoActionsAndTheTeachersActions) {
  dds::TransitionLayout layout;
  layout.obs_dim = 1;
  layout.act_dim = 2;
  layout.expert_dim = dds::ExpertDim(true, 2);  // rows [a0 a1 e0 e1 labelled]
  const size_t n = 2;
  WireBatch b = Numbered(layout, n);
  float* rows = b.data.data() + layout.action(n);
  rows[4] = 1.0f;  // row 0 labelled
  rows[9] = 0.0f;  // row 1 not
  BatchView view;
  const Batch batch = view.Of(layout, b.data.data(), b.flags.data(), nullptr, n);
  ASSERT_NE(batch.expert_act, nullptr);
  EXPECT_EQ(std::vector<float>(batch.act, batch.act + 4), (std::vector<float>{2, 3, 7, 8}));
  EXPECT_EQ(batch.expert_act[0], 4.0f);
  EXPECT_EQ(batch.expert_act[1], 5.0f);
  EXPECT_TRUE(std::isnan(batch.expert_act[2]));
  EXPECT_TRUE(std::isnan(batch.expert_act[3]));
  // reward follows the 2 x 5 action rows.
  EXPECT_EQ(batch.reward[0], 12.0f);
  EXPECT_EQ(batch.is_weights, nullptr);
}

}  // namespace
}  // namespace dtd3::learner
