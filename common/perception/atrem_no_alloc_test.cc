// ATREM's inference allocates nothing per call once warmed up: the fast
// path itself, AtremPredictor::Forward on it, and a whole pipeline tick
// with AtremTrackPredictor. Counts every operator new of its binary, so it
// has one of its own.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/env/vec_env.h"
#include "common/nn/policy.h"
#include "common/perception/atrem.h"
#include "common/perception/atrem_inference.h"
#include "common/perception/atrem_track_predictor.h"
#include "common/perception/perception_pipeline.h"
#include "common/perception/perception_test_util.h"
#include "common/perception/vec_env_pipeline_driver.h"
#include "common/util/alloc_counter_test_util.h"

namespace dtd3::perception {
namespace {

std::vector<float> Inputs(const AtremShape& shape, int n) {
  std::vector<float> x(static_cast<size_t>(n) * shape.input_floats());
  for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(std::sin(0.37 * static_cast<double>(i)));
  return x;
}

TEST(AtremNoAllocTest, ForwardDoesNotAllocateAfterWarmUp) {
  nn::SetTorchThreads(1);
  const AtremShape shape = AtremShape::Default();
  AtremPredictor predictor(shape, 1);
  AtremInference inference(shape, predictor.FlatParameters());
  const int max_n = 320;
  const std::vector<float> x = Inputs(shape, max_n);
  std::vector<float> d(2 * max_n), s(max_n), c(max_n);
  predictor.Forward(x.data(), max_n, {d.data(), s.data(), c.data()});  // warm-up: the largest n
  inference.Forward(x.data(), max_n, {d.data(), s.data(), c.data()});
  const long before = dtd3::testing::Allocations();
  double sink = 0;
  for (int r = 0; r < 20; ++r) {
    for (const int n : {1, 5, 80, 320}) {
      predictor.Forward(x.data(), n, {d.data(), s.data(), c.data()});
      sink += d[0];
      inference.Forward(x.data(), n, {d.data(), s.data(), c.data()});
      sink += c[n - 1];
    }
  }
  EXPECT_EQ(dtd3::testing::Allocations() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

// The rollout worker's use: every copy each tick through the pipeline, one
// AtremTrackPredictor::Predict per tick.
TEST(AtremNoAllocTest, PipelineWithAtremDoesNotAllocateAfterWarmUp) {
  nn::SetTorchThreads(1);
  const config::Config c = testing::S3d5Config({"perception.pag_kf=true"});
  config::Config with_atrem = c;
  with_atrem.mutable_perception()->set_atrem(true);
  constexpr int k = 8;
  env::VecEnv vec(c.env(), k, 5);
  AtremTrackPredictor predictor(AtremShape::FromConfig(c.perception(), c.env()), 1);
  PerceptionPipeline pipeline(with_atrem, k, &predictor);
  const testing::DriveResult r =
      testing::DriveAsTheRolloutWorker(&vec, &pipeline, 1500, [] { return dtd3::testing::Allocations(); });
  EXPECT_EQ(r.allocations, 0);
  EXPECT_GT(r.restarts, k);  // episodes ended and restarted
  EXPECT_GT(predictor.forward_calls(), 1000);
  EXPECT_TRUE(std::isfinite(r.sink));
}

}  // namespace
}  // namespace dtd3::perception
