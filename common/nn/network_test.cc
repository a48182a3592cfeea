// network.h's RawState: the set encoder's entity features computed once per
// batch and shared by every network that reads the batch.
#include "common/nn/network.h"

#include <gtest/gtest.h>

#include <vector>

#include "common/nn/set_encoder_test_util.h"

namespace dtd3::nn {
namespace {

constexpr int kAct = 2;

// Two encoders reading one RawState (the second reuses the features the
// first computed) give bit for bit what each gives on rows of its own, and a
// RawState of the wrong width is refused rather than misread.
TEST(RawStateTest, EncodersSharingARawStateGiveWhatFreshRowsGive) {
  const int n = 16, dim = testing::EncoderStateDim(false);
  at::Generator gen = at::detail::createCPUGenerator(7);
  Network a(NetworkKind::kSetEncoder, dim, kAct, 32, 1), b(NetworkKind::kSetEncoder, dim, kAct, 32, 1);
  ResetParameters(a, gen);
  ResetParameters(b, gen);
  std::vector<float> states = testing::RandomEncoderStates(n, false, 41);
  const torch::Tensor rows = torch::from_blob(states.data(), {n, dim}, torch::kFloat32);
  const torch::Tensor input = torch::randn({n, dim + kAct}, gen);

  const RawState shared(rows);
  const torch::Tensor a_shared = a.forward(input, shared), b_shared = b.forward(input, shared);
  const torch::Tensor a_again = a.forward(input, shared);
  EXPECT_TRUE(torch::equal(a_shared, a.forward(input, rows.clone())));
  EXPECT_TRUE(torch::equal(b_shared, b.forward(input, rows.clone())));
  EXPECT_TRUE(torch::equal(a_shared, a_again));
  EXPECT_FALSE(torch::equal(a_shared, b_shared));  // the two really are different networks

  Network fused(NetworkKind::kSetEncoder, testing::EncoderStateDim(true), kAct, 32, 1);
  EXPECT_THROW(fused.forward(torch::zeros({n, testing::EncoderStateDim(true) + kAct}), shared), c10::Error);
  EXPECT_THROW(a.forward(input.narrow(0, 0, n - 1), shared), c10::Error);  // rows and input disagree
}

}  // namespace
}  // namespace dtd3::nn
