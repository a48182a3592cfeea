#include "learner/atrem_online.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/nn/policy.h"
#include "common/perception/atrem_data.h"

namespace dtd3::learner {
namespace {

config::Config S3d5(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> sets = {"perception.pag_kf=true", "perception.atrem=true"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/s3d5.textproto", sets);
}

// Streams `data` into `online` in messages of 128 samples, as actors send them.
void Stream(const perception::AtremDataset& data, AtremOnline* online) {
  for (int first = 0; first < data.size(); first += 128) {
    const int n = std::min(128, data.size() - first);
    ASSERT_EQ(online
                  ->Add(data.inputs.data() + static_cast<size_t>(first) * data.input_floats,
                        data.target_m.data() + 2 * first, data.cv_m.data() + 2 * first, n, data.input_floats)
                  .message(),
              "");
  }
}

TEST(AtremOnlineTest, RefusesMalformedSamplesAndAddsNothing) {
  nn::SetTorchThreads(1);
  AtremOnline online(S3d5());
  const int f = 10 * 6;
  std::vector<float> in(2 * f, 0.1f), target(4, 0.5f), cv(4, 0.4f);
  EXPECT_EQ(online.Add(in.data(), target.data(), cv.data(), 2, f - 6).message(), "input_floats 54 != 60");
  EXPECT_EQ(online.Add(in.data(), target.data(), cv.data(), 0, f).message(), "count 0");
  in[f + 3] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(online.Add(in.data(), target.data(), cv.data(), 2, f).message(), "inputs[63] is not finite");
  in[f + 3] = 0.1f;
  target[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(online.Add(in.data(), target.data(), cv.data(), 2, f).message(), "targets_m/baseline_m[2] is not finite");
  EXPECT_EQ(online.samples_added(), 0);
  EXPECT_EQ(online.buffered(), 0);
  target[2] = 0.5f;
  EXPECT_TRUE(online.Add(in.data(), target.data(), cv.data(), 2, f).ok());
  EXPECT_EQ(online.buffered(), 2);
}

TEST(AtremOnlineTest, TrainsOnlyOnceEnoughSamplesAreBufferedAndOnlyEveryKthUpdate) {
  nn::SetTorchThreads(1);
  const config::Config c = S3d5({"perception.online.min_samples=300", "perception.online.train_every_updates=4",
                                 "perception.online.buffer_samples=500", "perception.predictor.batch_size=16"});
  const perception::AtremDataset data = perception::GenerateAtremDataset(c, {8, 1});
  ASSERT_GT(data.size(), 600);
  AtremOnline online(c);
  perception::AtremDataset first;
  first.input_floats = data.input_floats;
  for (int i = 0; i < 200; ++i) first.AppendFrom(data, i);
  Stream(first, &online);
  for (int u = 1; u <= 8; ++u) EXPECT_FALSE(online.AfterPolicyUpdate(u)) << "only 200 of 300 samples";
  Stream(data, &online);
  EXPECT_EQ(online.buffered(), 500) << "a ring of buffer_samples";
  EXPECT_EQ(online.samples_added(), 200 + data.size());
  int steps = 0;
  for (int u = 1; u <= 40; ++u) steps += online.AfterPolicyUpdate(u);
  EXPECT_EQ(steps, 10);
  EXPECT_EQ(online.steps(), 10);
  EXPECT_GT(online.train_seconds(), 0);
  online.ResumeSteps(1000);  // a learner that resumed a checkpoint after 1000 steps
  EXPECT_EQ(online.steps(), 1010);
}

// The drift probe: nothing until it holds kProbeSamples samples, then the
// first call records; without training nothing moves, and training moves
// the predictions (since the first call at least as far as since the last).
TEST(AtremOnlineTest, TheDriftProbeMeasuresHowFarPredictionsMoveAsItTrains) {
  nn::SetTorchThreads(1);
  const config::Config c = S3d5({"perception.online.min_samples=300", "perception.online.train_every_updates=1",
                                 "perception.predictor.batch_size=64"});
  const perception::AtremDataset data = perception::GenerateAtremDataset(c, {8, 1});
  ASSERT_GT(data.size(), 600);
  AtremOnline online(c);
  perception::AtremDataset first;
  first.input_floats = data.input_floats;
  for (int i = 0; i < AtremOnline::kProbeSamples - 1; ++i) first.AppendFrom(data, i);
  Stream(first, &online);
  EXPECT_TRUE(std::isnan(online.ProbeDrift().since_last_m)) << "one sample short of the probe";
  Stream(data, &online);
  EXPECT_TRUE(std::isnan(online.ProbeDrift().since_last_m)) << "the first full call only records";
  const AtremDrift still = online.ProbeDrift();
  EXPECT_EQ(still.since_last_m, 0.0);
  EXPECT_EQ(still.since_first_m, 0.0);
  for (int u = 1; u <= 20; ++u) ASSERT_TRUE(online.AfterPolicyUpdate(u));
  const AtremDrift moved = online.ProbeDrift();
  EXPECT_GT(moved.since_last_m, 1e-4);
  EXPECT_NEAR(moved.since_first_m, moved.since_last_m, 1e-9) << "one move since the first call";
  for (int u = 21; u <= 40; ++u) ASSERT_TRUE(online.AfterPolicyUpdate(u));
  const AtremDrift again = online.ProbeDrift();
  EXPECT_GT(again.since_last_m, 1e-4);
  EXPECT_GT(again.since_first_m, 0.0);
}

// Online training on streamed hindsight labels, judged by progressive
// validation: each message is predicted before it is trained on. The
// untrained network is constant velocity plus a near-zero correction; after
// 300 steps of 256 it is better than constant velocity on episodes it has
// never seen. Measured (one thread): before training 2.920 m against
// constant velocity's 2.919 m on the streamed training episodes; after 300
// steps 2.489 m against 2.547 m on 50 unseen episodes (ratio 0.977); NLL
// 0.10 -> -0.60; 27 ms per step of 256.
TEST(AtremOnlineTest, ProgressiveValidationShowsItLearnsBeyondConstantVelocity) {
  nn::SetTorchThreads(1);
  const config::Config c = S3d5({"perception.online.min_samples=1000", "perception.online.train_every_updates=1"});
  const perception::AtremDataset train = perception::GenerateAtremDataset(c, {200, 1});
  const perception::AtremDataset held_out = perception::GenerateAtremDataset(c, {50, 100001});
  AtremOnline online(c);
  Stream(train, &online);
  const AtremValidation before = online.TakeValidation();
  EXPECT_EQ(before.samples, train.size());
  double first_loss = 0, last_loss = 0;
  for (int u = 1; u <= 300; ++u) {
    ASSERT_TRUE(online.AfterPolicyUpdate(u));
    if (u <= 20) first_loss += online.last_loss() / 20;
    if (u > 280) last_loss += online.last_loss() / 20;
  }
  Stream(held_out, &online);
  const AtremValidation after = online.TakeValidation();
  std::printf("progressive RMSE before training %.3f m (CV %.3f m), after 300 steps %.3f m (CV %.3f m); loss %.3f -> "
              "%.3f; %.1f s training, %.1f s validating\n",
              before.atrem_rmse_m, before.cv_rmse_m, after.atrem_rmse_m, after.cv_rmse_m, first_loss, last_loss,
              online.train_seconds(), online.validate_seconds());
  EXPECT_LT(last_loss, first_loss - 0.3);
  EXPECT_LT(after.atrem_rmse_m, after.cv_rmse_m);
  EXPECT_LT(after.atrem_rmse_m / after.cv_rmse_m, before.atrem_rmse_m / before.cv_rmse_m);
}

// What the learner publishes is what an actor runs: loading the flat
// parameters into another network of the same shape gives bit-identical
// predictions.
TEST(AtremOnlineTest, PublishedParametersReproduceThePredictionsBitForBit) {
  nn::SetTorchThreads(1);
  const config::Config c = S3d5({"perception.online.min_samples=100", "perception.predictor.batch_size=32"});
  const perception::AtremDataset data = perception::GenerateAtremDataset(c, {4, 1});
  AtremOnline online(c);
  Stream(data, &online);
  for (int u = 1; u <= 20; ++u) online.AfterPolicyUpdate(u);
  perception::AtremPredictor actor_side(perception::AtremShape::FromConfig(c.perception(), c.env()), 99);
  ASSERT_EQ(actor_side.LayoutHash(), online.network().LayoutHash());
  actor_side.LoadFlatParameters(online.network().FlatParameters());
  const int n = std::min(200, data.size());
  std::vector<float> d1(2 * n), s1(n), c1(n), d2(2 * n), s2(n), c2(n);
  online.network().Forward(data.inputs.data(), n, {d1.data(), s1.data(), c1.data()});
  actor_side.Forward(data.inputs.data(), n, {d2.data(), s2.data(), c2.data()});
  EXPECT_EQ(d1, d2);
  EXPECT_EQ(s1, s2);
  EXPECT_EQ(c1, c2);
}

}  // namespace
}  // namespace dtd3::learner
