#include "common/perception/atrem.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/nn/policy.h"
#include "common/perception/atrem_data.h"
#include "common/perception/atrem_trainer.h"

namespace dtd3::perception {
namespace {

config::Config S3d5Config() {
  return config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/s3d5.textproto", {});
}

// Average ranks (ties share the mean rank), for Spearman's rho.
std::vector<double> Ranks(const std::vector<double>& v) {
  std::vector<int> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    for (size_t k = i; k <= j; ++k) rank[order[k]] = 0.5 * static_cast<double>(i + j);
    i = j + 1;
  }
  return rank;
}

double Spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const std::vector<double> ra = Ranks(a), rb = Ranks(b);
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(ra.begin(), ra.end(), 0.0) / n;
  const double mb = std::accumulate(rb.begin(), rb.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

// |pred_i - target_i| for [n, 2] arrays.
double Error(const std::vector<float>& pred, const std::vector<float>& target, int i) {
  return std::hypot(pred[2 * i] - target[2 * i], pred[2 * i + 1] - target[2 * i + 1]);
}

TEST(AtremShapeTest, DefaultsComeFromTheConfiguration) {
  const AtremShape s = AtremShape::Default();
  EXPECT_EQ(s.history_steps, 10);
  EXPECT_EQ(s.embed_width, 32);
  EXPECT_EQ(s.lstm_hidden, 32);
  EXPECT_EQ(s.attention_heads, 4);
  EXPECT_EQ(s.horizon_steps, 4);
  EXPECT_DOUBLE_EQ(s.horizon_s(), 2.0);
  EXPECT_DOUBLE_EQ(s.confidence_sigma_ref_m, 2.0);
  EXPECT_EQ(s.input_floats(), 60);
  EXPECT_NO_THROW(s.Check());
}

TEST(AtremShapeDeathTest, BadSizesAreABugNamingFieldAndValue) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  auto with = [](auto edit) {
    AtremShape s = AtremShape::Default();
    edit(s);
    return s;
  };
  AtremPredictor fine(with([](AtremShape&) {}));  // the default shape builds
  EXPECT_DEATH(AtremPredictor(with([](AtremShape& s) { s.attention_heads = 5; })),
               "AtremShape.attention_heads \\(5\\) must be >= 1 and divide 2 \\* lstm_hidden \\(64\\)");
  EXPECT_DEATH(AtremPredictor(with([](AtremShape& s) { s.attention_heads = 0; })), "attention_heads \\(0\\)");
  EXPECT_DEATH(AtremPredictor(with([](AtremShape& s) { s.history_steps = 1; })),
               "history_steps \\(1\\) must be in \\[2, 64\\]");
  EXPECT_DEATH(AtremPredictor(with([](AtremShape& s) { s.embed_width = 0; })), "embed_width \\(0\\)");
  EXPECT_DEATH(AtremPredictor(with([](AtremShape& s) { s.lstm_hidden = -1; })), "lstm_hidden \\(-1\\)");
  EXPECT_DEATH(AtremPredictor(with([](AtremShape& s) { s.horizon_steps = 0; })), "horizon_steps \\(0\\)");
  EXPECT_DEATH(AtremPredictor(with([](AtremShape& s) { s.dt_s = 0; })), "dt_s \\(0\\)");
  EXPECT_DEATH(AtremPredictor(with([](AtremShape& s) { s.confidence_sigma_ref_m = NAN; })),
               "confidence_sigma_ref_m \\(nan\\)");
  EXPECT_DEATH(AtremHistory(0), "history_steps \\(0\\) must be >= 1");
}

TEST(AtremPredictorTest, FlatParametersRoundTripBitIdentically) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  nn::SetTorchThreads(1);
  const AtremShape shape = AtremShape::Default();
  AtremPredictor a(shape, 1), b(shape, 2);
  ASSERT_EQ(a.LayoutHash(), b.LayoutHash());
  ASSERT_EQ(a.num_parameters(), b.num_parameters());
  const std::vector<float> flat = a.FlatParameters();
  ASSERT_EQ(flat.size(), a.num_parameters());
  EXPECT_NE(flat, b.FlatParameters());  // different seeds

  // A batch of arbitrary inputs; the two networks disagree before the load.
  const int n = 7;
  std::vector<float> x(static_cast<size_t>(n) * shape.input_floats());
  for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(std::sin(0.37 * static_cast<double>(i)));
  std::vector<float> da(2 * n), sa(n), ca(n), db(2 * n), sb(n), cb(n);
  a.Forward(x.data(), n, {da.data(), sa.data(), ca.data()});
  b.Forward(x.data(), n, {db.data(), sb.data(), cb.data()});
  EXPECT_NE(da, db);

  b.LoadFlatParameters(flat);
  const std::vector<float> back = b.FlatParameters();
  ASSERT_EQ(back.size(), flat.size());
  EXPECT_EQ(std::memcmp(back.data(), flat.data(), flat.size() * sizeof(float)), 0);
  b.Forward(x.data(), n, {db.data(), sb.data(), cb.data()});
  EXPECT_EQ(std::memcmp(da.data(), db.data(), da.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(sa.data(), sb.data(), sa.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(ca.data(), cb.data(), ca.size() * sizeof(float)), 0);
  for (int i = 0; i < n; ++i) {
    EXPECT_GT(sa[i], 0.0f);
    EXPECT_NEAR(ca[i], std::exp(-sa[i] / shape.confidence_sigma_ref_m), 1e-6);
  }

  // Another shape, another layout; wrong sizes are rejected, weights kept.
  AtremShape other = shape;
  other.lstm_hidden = 16;
  EXPECT_NE(AtremPredictor(other).LayoutHash(), a.LayoutHash());
  other = shape;
  other.horizon_steps = 6;  // same tensors, different meaning
  EXPECT_NE(AtremPredictor(other).LayoutHash(), a.LayoutHash());
  EXPECT_DEATH(b.LoadFlatParameters(flat.data(), flat.size() - 1), "check failed");
  EXPECT_EQ(b.FlatParameters(), flat);
}

TEST(AtremPredictorTest, ForwardRejectsBadArguments) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // LibTorch threads: re-run, no bare fork
  AtremPredictor p(AtremShape::Default());
  float in[60] = {}, d[2], s, c;
  EXPECT_DEATH(p.Forward(in, -1, {d, &s, &c}), "check failed");
  EXPECT_DEATH(p.Forward(in, 1, {d, nullptr, &c}), "check failed");
  EXPECT_NO_THROW(p.Forward(nullptr, 0, {}));
  EXPECT_DEATH(AtremTrainer(&p, 0.0), "check failed");
  AtremTrainer trainer(&p, 1e-3);
  EXPECT_DEATH(trainer.Step(in, d, 0), "check failed");
}

TEST(AtremHistoryTest, EncodesRelativeToTheLatestStateAndPadsTheFront) {
  AtremHistory h(3);
  h.Push({{10, 20}, {2, 0}, {0, 1}});
  float row[18];
  h.Encode(row);  // one state: all three steps are it, at the anchor
  for (int t = 0; t < 3; ++t) {
    EXPECT_FLOAT_EQ(row[6 * t + 0], 0.0f);
    EXPECT_FLOAT_EQ(row[6 * t + 2], static_cast<float>(2 / kAtremVelocityScaleMps));
    EXPECT_FLOAT_EQ(row[6 * t + 5], static_cast<float>(1 / kAtremAccelScaleMps2));
  }
  h.Push({{11, 20}, {2, 0}, {0, 0}});
  h.Push({{12, 21}, {2, 0}, {0, 0}});
  h.Push({{13, 22}, {1, 1}, {0, 0}});  // the first state falls out
  EXPECT_EQ(h.size(), 3);
  h.Encode(row);
  EXPECT_FLOAT_EQ(row[0], static_cast<float>(-2 / kAtremPositionScaleM));  // x of (11, 20) from (13, 22)
  EXPECT_FLOAT_EQ(row[1], static_cast<float>(-2 / kAtremPositionScaleM));
  EXPECT_FLOAT_EQ(row[6], static_cast<float>(-1 / kAtremPositionScaleM));
  EXPECT_FLOAT_EQ(row[12], 0.0f);
  EXPECT_FLOAT_EQ(row[15], static_cast<float>(1 / kAtremVelocityScaleMps));
}

// A noise-free threat at constant velocity: every step t with t + h inside
// the episode gets exactly one sample, labelled with the truth at t + h.
TEST(AtremLabelerTest, LabelsEachStepWithTheTruthHStepsLater) {
  const config::Config config = S3d5Config();
  const AtremShape shape = AtremShape::FromConfig(config.perception(), config.env());
  AtremLabeler labeler(shape, PagKfParams::FromConfig(config.perception().filter(), config.env()));
  AtremDataset data;
  data.input_floats = shape.input_floats();
  const int steps = 30, h = shape.horizon_steps;
  auto truth_at = [&](int t) {
    env::Threat threat;
    threat.track_id = 3;
    threat.vel = {1.0, 0.5};
    threat.pos = {20.0 + 1.0 * shape.dt_s * t, 30.0 + 0.5 * shape.dt_s * t};
    return threat;
  };
  for (int t = 0; t < steps; ++t) {
    const std::vector<env::Threat> truth = {truth_at(t)};
    env::SensorFrame frame;
    frame.tracks = {{3, truth[0].pos, false}};
    labeler.Step(frame, truth, &data);
  }
  ASSERT_EQ(data.size(), steps - h);
  for (int i = 0; i < data.size(); ++i) {
    const env::Vec2 future = truth_at(i + h).pos;
    // Stored as float: the anchor is rounded, the label is not.
    EXPECT_NEAR(data.target_m[2 * i], future.x - data.anchor_m[2 * i], 1e-5);
    EXPECT_NEAR(data.target_m[2 * i + 1], future.y - data.anchor_m[2 * i + 1], 1e-5);
    EXPECT_EQ(data.full_history[i], i + 1 >= shape.history_steps ? 1 : 0);
  }
  // Once the filter has converged, both baselines are right.
  const int last = data.size() - 1;
  EXPECT_NEAR(data.cv_m[2 * last], data.target_m[2 * last], 0.05);
  EXPECT_NEAR(data.kf_m[2 * last + 1], data.target_m[2 * last + 1], 0.05);
  EXPECT_LT(data.manoeuvre_m[last], 1e-9);

  // A track that vanishes from the truth before its label is known is dropped.
  labeler.Reset();
  data.Clear();
  env::SensorFrame frame;
  frame.tracks = {{3, truth_at(0).pos, false}};
  labeler.Step(frame, {truth_at(0)}, &data);
  for (int t = 1; t <= h; ++t) labeler.Step(env::SensorFrame{}, {}, &data);
  EXPECT_EQ(data.size(), 0);
}

// Trained in-process for kSteps Adam steps of 256 samples (about 18 s of one
// core) on 400 s3d5 episodes (~66,000 track samples, seeds 1-400), judged on
// 50 held-out episodes (seeds 100001-100050, ~8,300 samples) at h = 4 steps
// (2 s). "Manoeuvring": the true path bends more than 0.5 m away from the
// true constant-velocity path over the horizon (about half the samples).
// Both baselines use the same PAG-KF state the network reads.
//
// Measured (600 steps, one thread), RMSE of the predicted position:
//   manoeuvring (4255): ATREM 3.01 m, constant velocity 3.16 m, PAG-KF
//                       extrapolation 3.57 m (ratios 0.95, 0.84)
//   all (8285):         ATREM 2.50 m, CV 2.55 m, PAG-KF 2.98 m
//   Spearman(confidence, error) on all held-out samples: -0.61
// Asserted: ATREM <= 0.97 x CV and <= 0.90 x PAG-KF on manoeuvring tracks,
// < CV on all, and Spearman < -0.3. During tuning 300-1000 steps, batch
// 128-256, learning rates 0.003-0.005 and other sampling seeds all landed
// at 0.93-0.95 of CV on manoeuvring tracks;
// most of the remaining error is the filter's own error at the anchor
// (the label is the truth), which no predictor can remove.
TEST(AtremTrainingTest, BeatsExtrapolationAndKnowsWhereItIsWrong) {
  constexpr int kSteps = 600;
  nn::SetTorchThreads(1);
  const config::Config config = S3d5Config();
  const config::AtremConfig& cfg = config.perception().predictor();
  const AtremShape shape = AtremShape::FromConfig(config.perception(), config.env());
  const AtremDataset train = GenerateAtremDataset(config, {400, 1});
  const AtremDataset test = GenerateAtremDataset(config, {50, 100001});
  ASSERT_GT(train.size(), 50000);
  ASSERT_GT(test.size(), 5000);

  AtremPredictor predictor(shape, cfg.seed());
  AtremTrainer trainer(&predictor, cfg.learning_rate(), cfg.seed());
  double first_loss = 0, last_loss = 0;
  for (int s = 0; s < kSteps; ++s) {
    const double loss = trainer.StepOnSample(train, cfg.batch_size());
    if (s < 20) first_loss += loss / 20;
    if (s >= kSteps - 20) last_loss += loss / 20;
  }
  EXPECT_LT(last_loss, first_loss - 0.3);

  const int n = test.size();
  std::vector<float> disp(2 * n), sigma(n), conf(n);
  predictor.Forward(test.inputs.data(), n, {disp.data(), sigma.data(), conf.data()});
  enum { kAtrem, kCv, kKf };
  double sse_all[3] = {}, sse_man[3] = {};
  int n_man = 0;
  std::vector<double> error(n), confidence(n);
  for (int i = 0; i < n; ++i) {
    const double e[3] = {Error(disp, test.target_m, i), Error(test.cv_m, test.target_m, i),
                         Error(test.kf_m, test.target_m, i)};
    const bool manoeuvring = test.manoeuvre_m[i] > 0.5;
    for (int k = 0; k < 3; ++k) {
      sse_all[k] += e[k] * e[k];
      if (manoeuvring) sse_man[k] += e[k] * e[k];
    }
    n_man += manoeuvring;
    error[i] = e[kAtrem];
    confidence[i] = conf[i];
  }
  ASSERT_GT(n_man, n / 4);
  auto rmse = [](const double* sse, int k, int count) { return std::sqrt(sse[k] / count); };
  const double rho = Spearman(confidence, error);
  std::printf("manoeuvring (%d): ATREM %.3f m, CV %.3f m, PAG-KF %.3f m\n", n_man, rmse(sse_man, kAtrem, n_man),
              rmse(sse_man, kCv, n_man), rmse(sse_man, kKf, n_man));
  std::printf("all (%d): ATREM %.3f m, CV %.3f m, PAG-KF %.3f m; Spearman(confidence, error) %.3f\n", n,
              rmse(sse_all, kAtrem, n), rmse(sse_all, kCv, n), rmse(sse_all, kKf, n), rho);
  EXPECT_LE(rmse(sse_man, kAtrem, n_man), 0.97 * rmse(sse_man, kCv, n_man));
  EXPECT_LE(rmse(sse_man, kAtrem, n_man), 0.90 * rmse(sse_man, kKf, n_man));
  EXPECT_LT(rmse(sse_all, kAtrem, n), rmse(sse_all, kCv, n));
  EXPECT_LT(rho, -0.3);
}

}  // namespace
}  // namespace dtd3::perception
