// The torch-free AtremPredictor (atrem_lean.cc, dtd3_atrem_lean) and the
// perception front end built on it, in a binary that links no LibTorch: the
// layout the LibTorch build reports, the flat vector, Forward against
// AtremInference on the same weights (which atrem_inference_test.cc checks
// against the LibTorch module), and BuildPerceptionFrontEnd with
// perception.atrem on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/env/uav_env.h"
#include "common/nn/policy.h"
#include "common/perception/atrem.h"
#include "common/perception/atrem_inference.h"
#include "common/perception/atrem_layout.h"
#include "common/perception/atrem_model.h"
#include "common/perception/front_end.h"
#include "common/util/loaded_libraries.h"

namespace dtd3::perception {
namespace {

config::Config S3d5(const std::vector<std::string>& overrides) {
  return config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/s3d5.textproto", overrides);
}

TEST(AtremLeanTest, LibTorchIsNotLoaded) {
  EXPECT_NE(util::FirstMappedLibrary({"libopenblas"}), "") << "reads the shared libraries of the process";
  EXPECT_EQ(util::MappedLibTorch(), "");
}

std::vector<float> RandomFlat(const AtremShape& shape, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 0.2f);
  std::vector<float> flat(AtremParameterCount(shape));
  for (float& x : flat) x = normal(rng);
  return flat;
}

std::vector<float> RandomInputs(const AtremShape& shape, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<float> x(static_cast<size_t>(n) * shape.input_floats());
  for (float& v : x) v = normal(rng);
  return x;
}

TEST(AtremLeanTest, LayoutIsTheLibTorchBuildsAndFlatParametersRoundTrip) {
  const config::Config c = S3d5({});
  const AtremShape shape = AtremShape::FromConfig(c.perception(), c.env());
  AtremPredictor p(shape, 3);
  // atrem_layout_test.cc: the LibTorch build's (and every earlier build's) manifest values.
  EXPECT_EQ(p.LayoutHash(), 4383552894467901887u);
  EXPECT_EQ(p.num_parameters(), 37123u);
  EXPECT_EQ(p.FlatParameters().size(), p.num_parameters());
  EXPECT_EQ(p.ParameterNames(), AtremParameterNames(shape));
  EXPECT_EQ(p.shape().DebugString(), shape.DebugString());
  const std::vector<float> flat = RandomFlat(shape, 1);
  p.LoadFlatParameters(flat);
  EXPECT_EQ(p.FlatParameters(), flat);
  std::vector<float> into;
  p.FlatParametersInto(&into);
  EXPECT_EQ(into, flat);
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // OpenBLAS may have threads: re-run, no bare fork
  EXPECT_DEATH(p.LoadFlatParameters(flat.data(), flat.size() - 1), "check failed");
  float d[2], s, conf;
  EXPECT_DEATH(p.TorchForward(flat.data(), 1, {d, &s, &conf}), "needs the LibTorch build");
}

struct Outputs {
  explicit Outputs(int n) : d(2 * n), s(n), c(n) {}
  AtremOutputs view() { return {d.data(), s.data(), c.data()}; }
  bool operator==(const Outputs& o) const { return d == o.d && s == o.s && c == o.c; }
  std::vector<float> d, s, c;
};

TEST(AtremLeanTest, ForwardIsAtremInferenceOnTheSameWeights) {
  nn::SetTorchThreads(1);
  const AtremShape shape = AtremShape::Default();
  AtremPredictor p(shape, 4);
  for (uint32_t seed : {1u, 2u}) {  // the second load refreshes the built AtremInference
    const std::vector<float> flat = RandomFlat(shape, seed);
    p.LoadFlatParameters(flat);
    AtremInference reference(shape, flat);
    for (int n : {1, 7, 80}) {
      const std::vector<float> x = RandomInputs(shape, n, n + seed);
      Outputs got(n), expected(n);
      p.Forward(x.data(), n, got.view());
      reference.Forward(x.data(), n, expected.view());
      EXPECT_TRUE(got == expected) << "seed " << seed << " n " << n;
      for (float conf : got.c) EXPECT_TRUE(conf > 0 && conf <= 1) << conf;
    }
  }
  p.Forward(nullptr, 0, {});  // a no-op
}

// Torch's default initialisation per kind of parameter (atrem_lean.cc),
// reproducible per seed.
TEST(AtremLeanTest, InitialWeightsHaveTheTorchBuildsDistributions) {
  const AtremShape shape = AtremShape::Default();
  const std::vector<float> a = AtremPredictor(shape, 1).FlatParameters();
  EXPECT_EQ(a, AtremPredictor(shape, 1).FlatParameters());
  EXPECT_NE(a, AtremPredictor(shape, 2).FlatParameters());
  size_t at = 0;
  for (const util::ParameterShape& p : AtremParameterShapes(shape)) {
    double lo = 1e9, hi = -1e9;
    for (size_t i = 0; i < p.numel(); ++i, ++at) {
      lo = std::min(lo, static_cast<double>(a[at]));
      hi = std::max(hi, static_cast<double>(a[at]));
    }
    if (p.name == "gate" || p.name == "embed_norm.bias" || p.name == "head_fc2.bias") {
      EXPECT_EQ(lo, 0.0) << p.name;
      EXPECT_EQ(hi, 0.0) << p.name;
      continue;
    }
    if (p.name == "embed_norm.weight") {
      EXPECT_EQ(lo, 1.0) << p.name;
      EXPECT_EQ(hi, 1.0) << p.name;
      continue;
    }
    const bool lstm = p.name.rfind("lstm.", 0) == 0;
    // A Linear's bias has its weight's bound: the input width of the layer.
    const std::string layer = p.name.substr(0, p.name.find('.'));
    int64_t fan_in = shape.lstm_hidden;
    if (!lstm) {
      for (const util::ParameterShape& w : AtremParameterShapes(shape)) {
        if (w.name == layer + ".weight") fan_in = w.dims[1];
      }
    }
    const double bound = (p.name == "head_fc2.weight" ? 0.1 : 1.0) / std::sqrt(static_cast<double>(fan_in));
    EXPECT_GE(lo, -bound) << p.name;
    EXPECT_LE(hi, bound) << p.name;
    EXPECT_LT(lo, -0.5 * bound) << p.name;  // spread over the interval
    EXPECT_GT(hi, 0.5 * bound) << p.name;
  }
  EXPECT_EQ(at, a.size());
}

// What an actor does: the front end of its configuration, then the
// learner's ATREM weights loaded between ticks.
TEST(AtremLeanTest, FrontEndWithAtremRunsTheTorchFreeNetwork) {
  nn::SetTorchThreads(1);
  const config::Config off = S3d5({"perception.pag_kf=true"});
  const config::Config on = S3d5({"perception.pag_kf=true", "perception.atrem=true"});
  PerceptionFrontEnd front = BuildPerceptionFrontEnd(on, 1);
  ASSERT_NE(front.atrem, nullptr);
  ASSERT_NE(front.pipeline, nullptr);
  const auto without = MakePerceptionFrontEnd(off, 1);
  ASSERT_EQ(front.pipeline->state_dim(), without->state_dim());
  EXPECT_EQ(front.atrem->num_parameters(), AtremParameterCount(AtremShape::FromConfig(on.perception(), on.env())));

  env::UavEnv env(on.env());
  std::vector<float> obs(env.obs_dim()), a(front.pipeline->state_dim()), b(without->state_dim()),
      a2(front.pipeline->state_dim());
  env.Reset(7, obs.data());
  int copy = 0;
  uint8_t start = 1;
  const env::SensorFrame* frame = &env.sensor();
  front.pipeline->Process({1, &copy, obs.data(), &frame, &start}, a.data());
  without->Process({1, &copy, obs.data(), &frame, &start}, b.data());
  auto differing = [](const std::vector<float>& x, const std::vector<float>& y) {
    int n = 0;
    for (size_t i = 0; i < x.size(); ++i) n += x[i] != y[i];
    return n;
  };
  // Same filtered block; only the future block (5 positions, 5 confidences) differs.
  EXPECT_GT(differing(a, b), 0);
  EXPECT_LE(differing(a, b), 15);

  // The learner's bundle: other weights, other predictions for the same frame.
  front.atrem->LoadFlatParameters(RandomFlat(front.atrem->shape(), 9));
  PerceptionFrontEnd again = BuildPerceptionFrontEnd(on, 1);
  again.atrem->LoadFlatParameters(front.atrem->FlatParameters());
  std::vector<float> a3(a.size());
  front.pipeline->Process({1, &copy, obs.data(), &frame, &start}, a2.data());
  again.pipeline->Process({1, &copy, obs.data(), &frame, &start}, a3.data());
  EXPECT_GT(differing(a, a2), 0);
  EXPECT_LE(differing(a, a2), 15);
  EXPECT_EQ(a2, a3);

  // A model directory (perception.atrem_init or a checkpoint's) loads too.
  const std::string dir = (std::filesystem::path(::testing::TempDir()) / "dtd3_atrem_lean_test").string();
  ASSERT_TRUE(SaveAtremModel(dir, *front.atrem, "lean test").ok());
  const PerceptionFrontEnd from_dir = BuildPerceptionFrontEnd(on, 1, dir);
  EXPECT_EQ(from_dir.atrem->FlatParameters(), front.atrem->FlatParameters());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dtd3::perception
