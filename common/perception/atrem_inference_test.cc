// AtremInference (the torch-free path AtremPredictor::Forward runs) against
// the LibTorch module's forward (AtremPredictor::TorchForward).
//
// Measured at the default sizes on weights after 30 Adam steps, random and
// real (s3d5) inputs, n = 1, 7, 80, 320: max |difference| of the
// displacement 4.8e-7 m, of sigma 4.8e-7 m, of the confidence 9e-8 (float32
// rounding: another summation order, approximated exp / tanh / erf).
// Asserted: displacement and sigma within 1e-4 m + 1e-4 relative,
// confidence within 1e-5.
#include "common/perception/atrem_inference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/nn/policy.h"
#include "common/perception/atrem.h"
#include "common/perception/atrem_data.h"
#include "common/perception/atrem_trainer.h"

namespace dtd3::perception {
namespace {

config::Config S3d5Config() {
  return config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/s3d5.textproto", {});
}

struct Outputs {
  explicit Outputs(int n) : d(2 * n), s(n), c(n) {}
  AtremOutputs view() { return {d.data(), s.data(), c.data()}; }
  std::vector<float> d, s, c;
};

struct Diff {
  double displacement = 0, sigma = 0, confidence = 0;
};

// Max |fast - torch|; the EXPECTs carry the tolerance of the header.
Diff Compare(const Outputs& fast, const Outputs& torch, int n, const std::string& what) {
  Diff diff;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 2; ++k) {
      const double a = fast.d[2 * i + k], b = torch.d[2 * i + k];
      diff.displacement = std::max(diff.displacement, std::abs(a - b));
      EXPECT_NEAR(a, b, 1e-4 + 1e-4 * std::abs(b)) << what << " track " << i;
    }
    diff.sigma = std::max(diff.sigma, std::abs(double(fast.s[i]) - torch.s[i]));
    diff.confidence = std::max(diff.confidence, std::abs(double(fast.c[i]) - torch.c[i]));
    EXPECT_NEAR(fast.s[i], torch.s[i], 1e-4 + 1e-4 * std::abs(torch.s[i])) << what << " track " << i;
    EXPECT_NEAR(fast.c[i], torch.c[i], 1e-5) << what << " track " << i;
  }
  std::printf("%s n=%d: max |diff| displacement %.3g m, sigma %.3g m, confidence %.3g\n", what.c_str(), n,
              diff.displacement, diff.sigma, diff.confidence);
  return diff;
}

Diff FastVsTorch(AtremPredictor& p, const float* x, int n, const std::string& what) {
  Outputs fast(n), torch(n);
  p.Forward(x, n, fast.view());
  p.TorchForward(x, n, torch.view());
  return Compare(fast, torch, n, what);
}

// Inputs of the scale the encoder produces (positions within +-2, the rest
// within +-1.5), including exact duplicates of the last step (new tracks).
std::vector<float> RandomInputs(const AtremShape& shape, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.5f, 1.5f);
  std::vector<float> x(static_cast<size_t>(n) * shape.input_floats());
  for (float& v : x) v = u(rng);
  for (int i = 0; i < n; i += 3) {  // padded rows: every step equal, anchor at 0
    float* row = x.data() + static_cast<size_t>(i) * shape.input_floats();
    for (int t = 0; t < shape.history_steps; ++t) {
      for (int f = 0; f < kAtremStepFeatures; ++f) {
        row[t * kAtremStepFeatures + f] = f < 2 ? 0.0f : row[(shape.history_steps - 1) * kAtremStepFeatures + f];
      }
    }
  }
  return x;
}

class AtremInferenceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    nn::SetTorchThreads(1);
    config_ = new config::Config(S3d5Config());
    data_ = new AtremDataset(GenerateAtremDataset(*config_, {6, 1}));
  }
  static void TearDownTestSuite() {
    delete data_;
    delete config_;
  }
  static config::Config* config_;
  static AtremDataset* data_;
};
config::Config* AtremInferenceTest::config_ = nullptr;
AtremDataset* AtremInferenceTest::data_ = nullptr;

TEST_F(AtremInferenceTest, LayoutMatchesTheTorchModule) {
  for (const AtremShape& shape : {AtremShape::Default(), AtremShape{4, 8, 6, 3, 2, 0.5, 1.5}}) {
    AtremPredictor p(shape);
    const auto layout = AtremInference::ParameterLayout(shape);
    const std::vector<std::string> names = p.ParameterNames();
    ASSERT_EQ(layout.size(), names.size());
    for (size_t i = 0; i < names.size(); ++i) EXPECT_EQ(layout[i].first, names[i]) << i;
    EXPECT_EQ(AtremInference::NumParameters(shape), p.num_parameters());
  }
  // 0.63 MFLOP per track at the defaults (the formula of the header).
  EXPECT_NEAR(AtremInference::FlopsPerTrack(AtremShape::Default()), 633792, 1);
}

TEST_F(AtremInferenceTest, MatchesTheTorchForwardOnTrainedWeights) {
  const AtremShape shape = AtremShape::FromConfig(config_->perception(), config_->env());
  AtremPredictor p(shape, 5);
  AtremTrainer trainer(&p, 3e-3, 5);
  for (int s = 0; s < 30; ++s) trainer.StepOnSample(*data_, 64);
  ASSERT_GE(data_->size(), 320);
  Diff worst;
  for (const int n : {1, 7, 80, 320}) {
    const std::vector<float> x = RandomInputs(shape, n, 10 + n);
    const Diff random = FastVsTorch(p, x.data(), n, "random");
    // Real histories: a stride through the s3d5 samples.
    std::vector<float> real(static_cast<size_t>(n) * shape.input_floats());
    const int stride = data_->size() / n;
    for (int i = 0; i < n; ++i) {
      std::memcpy(&real[static_cast<size_t>(i) * shape.input_floats()],
                  &data_->inputs[static_cast<size_t>(i) * stride * shape.input_floats()],
                  sizeof(float) * shape.input_floats());
    }
    const Diff measured = FastVsTorch(p, real.data(), n, "s3d5");
    for (const Diff& d : {random, measured}) {
      worst.displacement = std::max(worst.displacement, d.displacement);
      worst.sigma = std::max(worst.sigma, d.sigma);
      worst.confidence = std::max(worst.confidence, d.confidence);
    }
  }
  std::printf("worst: displacement %.3g m, sigma %.3g m, confidence %.3g\n", worst.displacement, worst.sigma,
              worst.confidence);
}

TEST_F(AtremInferenceTest, MatchesOnAnotherShapeWithSaturatedLogVariance) {
  const AtremShape shape{4, 8, 6, 3, 2, 0.5, 1.5};  // T, d, H, heads, h, dt, sigma_ref
  AtremPredictor p(shape, 9);
  std::vector<float> flat = p.FlatParameters();
  // The log-variance head's bias pushed past both clamps for some inputs.
  flat[flat.size() - 1] = 7.0f;
  p.LoadFlatParameters(flat);
  const std::vector<float> x = RandomInputs(shape, 40, 3);
  FastVsTorch(p, x.data(), 40, "small shape, s clamped high");
  flat[flat.size() - 1] = -13.0f;
  p.LoadFlatParameters(flat);
  FastVsTorch(p, x.data(), 40, "small shape, s clamped low");
}

TEST_F(AtremInferenceTest, PicksUpNewWeightsAfterTrainerStepsAndLoads) {
  const AtremShape shape = AtremShape::Default();
  AtremPredictor p(shape, 1);
  const int n = 80;
  const std::vector<float> x = RandomInputs(shape, n, 77);
  Outputs before(n), after(n);
  p.Forward(x.data(), n, before.view());

  AtremTrainer trainer(&p, 1e-2, 2);
  trainer.StepOnSample(*data_, 64);
  p.Forward(x.data(), n, after.view());
  EXPECT_NE(before.d, after.d);  // the step changed the fast path's weights
  FastVsTorch(p, x.data(), n, "after a trainer step");

  AtremPredictor other(shape, 2);
  p.LoadFlatParameters(other.FlatParameters());
  Outputs loaded(n), reference(n);
  p.Forward(x.data(), n, loaded.view());
  other.Forward(x.data(), n, reference.view());
  EXPECT_EQ(loaded.d, reference.d);
  EXPECT_EQ(loaded.s, reference.s);
  EXPECT_EQ(loaded.c, reference.c);
  FastVsTorch(p, x.data(), n, "after LoadFlatParameters");

  // A stand-alone AtremInference from the flat vector is the same function.
  AtremInference standalone(shape, p.FlatParameters());
  Outputs direct(n);
  standalone.Forward(x.data(), n, direct.view());
  EXPECT_EQ(direct.d, loaded.d);
  EXPECT_EQ(direct.c, loaded.c);
}

TEST_F(AtremInferenceTest, RejectsBadArguments) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  const AtremShape shape = AtremShape::Default();
  std::vector<float> flat(AtremInference::NumParameters(shape), 0.01f);
  EXPECT_DEATH(AtremInference(shape, flat.data(), flat.size() - 1), "check failed");
  AtremShape bad = shape;
  bad.attention_heads = 5;
  EXPECT_DEATH(AtremInference(bad, flat), "attention_heads \\(5\\)");
  AtremInference inference(shape, flat);
  float in[60] = {}, d[2], s, c;
  EXPECT_DEATH(inference.Forward(in, -1, {d, &s, &c}), "check failed");
  EXPECT_DEATH(inference.Forward(in, 1, {d, &s, nullptr}), "check failed");
  EXPECT_NO_THROW(inference.Forward(nullptr, 0, {}));
  EXPECT_DEATH(inference.LoadFlatParameters(flat.data(), 3), "check failed");
  AtremPredictor p(shape);
  EXPECT_DEATH(p.TorchForward(in, -1, {d, &s, &c}), "check failed");
}

}  // namespace
}  // namespace dtd3::perception
