#include "common/perception/fusion.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dtd3::perception {
namespace {

// A filter that has followed a straight track at 1 m/s along x for 10 steps.
PagKalmanFilter TrackedFilter() {
  PagKalmanFilter f;
  f.Start({0, 0});
  for (int k = 1; k <= 10; ++k) {
    f.Predict();
    f.Update({0.5 * k, 0});
  }
  return f;
}

TEST(FusionTest, FullConfidenceGivesThePrediction) {
  const PagKalmanFilter f = TrackedFilter();
  const FusionParams p;
  const env::Vec2 p_net{9.0, 1.0};
  const FusedPrediction out = FusePrediction(f, p_net, 1.0, p);
  EXPECT_EQ(out.alpha, 1.0);
  EXPECT_EQ(out.fused.x, p_net.x);
  EXPECT_EQ(out.fused.y, p_net.y);
}

TEST(FusionTest, ZeroConfidenceGivesTheFiltersPseudoUpdatedPosition) {
  const PagKalmanFilter f = TrackedFilter();
  const FusionParams p;
  const env::Vec2 p_net{8.0, 0.5};
  const FusedPrediction out = FusePrediction(f, p_net, 0.0, p);
  // p_kf computed by hand: propagate h steps, one gated update with
  // R = (sigma_b / c_min)^2 I.
  StateEstimate ahead = f.PredictAhead(p.horizon_steps);
  const double std_m = p.sigma_b_m / p.min_confidence;
  f.PseudoUpdate(p_net, std_m * std_m * Eigen::Matrix2d::Identity(), &ahead);
  EXPECT_EQ(out.alpha, 0.0);
  EXPECT_EQ(out.fused.x, ahead.position().x);
  EXPECT_EQ(out.fused.y, ahead.position().y);
  EXPECT_EQ(out.p_kf.x, ahead.position().x);
  // With so little confidence p_kf stays near the extrapolation (~7 m).
  const Extrapolation ex = FilterExtrapolation(f, p);
  EXPECT_NEAR(out.p_kf.x, ex.position.x, 0.1);
}

TEST(FusionTest, PseudoMeasurementPullsHarderWithConfidence) {
  const PagKalmanFilter f = TrackedFilter();
  const FusionParams p;
  const env::Vec2 p_net{7.0, 1.0};  // within the gate of the extrapolation
  const double y_ex = FilterExtrapolation(f, p).position.y;
  double prev = std::fabs(y_ex - p_net.y);
  for (double c : {0.1, 0.4, 0.9}) {
    const FusedPrediction out = FusePrediction(f, p_net, c, p);
    const double gap = std::fabs(out.p_kf.y - p_net.y);
    EXPECT_LT(gap, prev) << "confidence " << c;
    prev = gap;
  }
}

TEST(FusionTest, AFarPredictionIsGatedLikeAnOutlier) {
  const PagKalmanFilter f = TrackedFilter();
  const FusionParams p;
  const FusedPrediction out = FusePrediction(f, {7.0, 40.0}, 0.8, p);
  EXPECT_TRUE(out.pseudo_update.gated());
}

TEST(FusionTest, ConstantAlphaMode) {
  const PagKalmanFilter f = TrackedFilter();
  FusionParams p;
  p.alpha_from_confidence = false;
  p.alpha_constant = 0.25;
  const env::Vec2 p_net{7.5, 0.4};
  const FusedPrediction out = FusePrediction(f, p_net, 0.9, p);
  EXPECT_EQ(out.alpha, 0.25);
  EXPECT_NEAR(out.fused.x, 0.25 * p_net.x + 0.75 * out.p_kf.x, 1e-12);
  EXPECT_NEAR(out.fused.y, 0.25 * p_net.y + 0.75 * out.p_kf.y, 1e-12);
}

TEST(FusionTest, ExtrapolationConfidenceFallsWithTheHorizon) {
  const PagKalmanFilter f = TrackedFilter();
  FusionParams p;
  double prev = 1.0;
  for (int h : {0, 2, 4, 8}) {
    p.horizon_steps = h;
    const Extrapolation ex = FilterExtrapolation(f, p);
    const double expected = std::exp(-f.PredictAhead(h).position_std_m() / p.confidence_sigma_ref_m);
    EXPECT_DOUBLE_EQ(ex.confidence, expected);
    EXPECT_LT(ex.confidence, prev);
    prev = ex.confidence;
  }
  p.horizon_steps = 4;
  EXPECT_NEAR(FilterExtrapolation(f, p).position.x, 5.0 + 4 * 0.5, 0.05);  // 1 m/s for 2 s
}

TEST(FusionDeathTest, ConfidenceOutsideTheUnitIntervalIsACheckFailure) {
  const PagKalmanFilter f = TrackedFilter();
  EXPECT_DEATH(FusePrediction(f, {0, 0}, 1.5, FusionParams{}), "confidence");
  EXPECT_DEATH(FusePrediction(f, {0, 0}, std::nan(""), FusionParams{}), "confidence");
}

}  // namespace
}  // namespace dtd3::perception
