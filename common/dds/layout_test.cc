// The transition layout generated from the field list (transition_fields.h):
// the blocks tile a batch's data and flags exactly, in the order the wire
// format documents (idl/wire.idl), and a record row holds the same fields in
// the same order.
#include "common/dds/layout.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace dtd3::dds {
namespace {

TransitionLayout WithTeacher() {
  TransitionLayout l;
  l.obs_dim = 72;
  l.act_dim = 2;
  l.expert_dim = ExpertDim(true, 2);
  return l;
}

TEST(TransitionLayoutTest, BlocksTileTheBatchInTheWireOrder) {
  const TransitionLayout l = WithTeacher();
  const size_t n = 50;
  const size_t aw = static_cast<size_t>(l.action_width());
  ASSERT_EQ(aw, 5u);
  // idl/wire.idl: data = obs act reward cost next_obs, flags = terminated truncated.
  EXPECT_EQ(l.obs(n), 0u);
  EXPECT_EQ(l.action(n), n * 72);
  EXPECT_EQ(l.reward(n), n * (72 + aw));
  EXPECT_EQ(l.cost(n), n * (72 + aw + 1));
  EXPECT_EQ(l.next_obs(n), n * (72 + aw + 2));
  EXPECT_EQ(l.next_obs(n) + n * 72, n * static_cast<size_t>(l.floats_per_item()));
  EXPECT_EQ(l.floats_per_item(), 2 * 72 + 5 + 2);
  EXPECT_EQ(l.terminated(n), 0u);
  EXPECT_EQ(l.truncated(n), n);
  EXPECT_EQ(TransitionLayout::kFlagsPerItem, 2);
}

TEST(TransitionLayoutTest, EveryValueOfABatchBelongsToExactlyOneField) {
  const TransitionLayout l = WithTeacher();
  const size_t n = 7;
  std::vector<int> data_owner(n * l.floats_per_item(), -1), flag_owner(n * TransitionLayout::kFlagsPerItem, -1);
  for (int k = 0; k < kNumTransitionFields; ++k) {
    const Field f = static_cast<Field>(k);
    std::vector<int>& owner = kTransitionFields[k].flag ? flag_owner : data_owner;
    const size_t begin = l.Block(f, n), end = begin + n * static_cast<size_t>(l.Width(f));
    ASSERT_LE(end, owner.size()) << kTransitionFields[k].name;
    for (size_t i = begin; i < end; ++i) {
      EXPECT_EQ(owner[i], -1) << kTransitionFields[k].name << " overlaps field " << owner[i] << " at " << i;
      owner[i] = k;
    }
  }
  for (size_t i = 0; i < data_owner.size(); ++i) EXPECT_NE(data_owner[i], -1) << "data[" << i << "] has no field";
  for (size_t i = 0; i < flag_owner.size(); ++i) EXPECT_NE(flag_owner[i], -1) << "flags[" << i << "] has no field";
}

TEST(TransitionLayoutTest, ARecordRowHoldsTheFieldsInListOrder) {
  const TransitionLayout l = WithTeacher();
  int at = 0;
  for (int k = 0; k < kNumTransitionFields; ++k) {
    const Field f = static_cast<Field>(k);
    EXPECT_EQ(l.RowOffset(f), at) << kTransitionFields[k].name;
    at += l.Width(f);
  }
  EXPECT_EQ(at, l.row_floats());
  EXPECT_EQ(l.RowOffset(Field::reward), 72 + 5) << "reward follows s and the action row with its teacher block";
  EXPECT_EQ(std::string(InfoOf(Field::next_obs).name), "next_obs");
}

TEST(TransitionLayoutTest, WidthsFollowTheLayoutsSizes) {
  TransitionLayout l;
  l.obs_dim = 29;
  l.act_dim = 2;
  EXPECT_EQ(l.Width(Field::obs), 29);
  EXPECT_EQ(l.Width(Field::action), 2) << "no teacher block";
  EXPECT_EQ(l.Width(Field::terminated), 1);
  l.expert_dim = ExpertDim(true, 2);
  EXPECT_EQ(l.Width(Field::action), 5) << "the action, the teacher's action and its label";
}

}  // namespace
}  // namespace dtd3::dds
