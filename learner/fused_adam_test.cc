// Checks FusedAdam against torch::optim::Adam (the reference the anchor
// uses). The only torch-including test file of learner/.
#include "learner/fused_adam.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <vector>

namespace dtd3::learner {
namespace {

TEST(FusedAdamTest, MatchesTorchAdamOverManySteps) {
  torch::manual_seed(0);
  const std::vector<torch::Tensor> shapes = {torch::randn({7, 5}), torch::randn({5}), torch::randn({300})};
  std::vector<torch::Tensor> ref, ours;
  for (const auto& t : shapes) {
    ref.push_back(t.clone().requires_grad_(true));
    ours.push_back(t.clone());
  }
  torch::optim::Adam reference(ref, torch::optim::AdamOptions(3e-3));
  FusedAdam adam(3e-3, {35, 5, 300});
  for (int step = 0; step < 50; ++step) {
    std::vector<torch::Tensor> grads;
    for (const auto& t : shapes) grads.push_back(torch::randn_like(t) * (step % 7 + 0.1));
    for (size_t i = 0; i < ref.size(); ++i) ref[i].mutable_grad() = grads[i].clone();
    reference.step();
    std::vector<float*> params;
    std::vector<const float*> grad_ptrs;
    for (size_t i = 0; i < ours.size(); ++i) {
      params.push_back(ours[i].data_ptr<float>());
      grad_ptrs.push_back(grads[i].data_ptr<float>());
    }
    adam.Step(params, grad_ptrs);
  }
  EXPECT_EQ(adam.steps(), 50);
  for (size_t i = 0; i < ref.size(); ++i) {
    // Same formula in float32; only rounding order may differ.
    EXPECT_TRUE(torch::allclose(ours[i], ref[i].detach(), /*rtol=*/1e-5, /*atol=*/1e-6))
        << (ours[i] - ref[i].detach()).abs().max().item<float>();
    // And the parameters did move (~lr per step), so the check means something.
    EXPECT_GT((ours[i] - shapes[i]).abs().max().item<float>(), 1e-2f);
  }
}

TEST(FusedAdamTest, ConstantGradientStepsByLearningRate) {
  // With a constant gradient the bias-corrected moments are exact: every
  // step moves each parameter by lr * g / (|g| + eps) ~ lr * sign(g).
  FusedAdam adam(0.01, {2});
  float p[2] = {1.0f, 1.0f};
  const float g[2] = {4.0f, -0.5f};
  for (int i = 0; i < 10; ++i) adam.Step({p}, {g});
  EXPECT_NEAR(p[0], 1.0f - 0.1f, 1e-5f);
  EXPECT_NEAR(p[1], 1.0f + 0.1f, 1e-5f);
}

}  // namespace
}  // namespace dtd3::learner
