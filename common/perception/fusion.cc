#include "common/perception/fusion.h"

#include <algorithm>
#include <cmath>

#include "common/util/check.h"

namespace dtd3::perception {

FusionParams FusionParams::FromConfig(const config::FusionConfig& c) {
  FusionParams p;
  p.horizon_steps = c.horizon_steps();
  p.sigma_b_m = c.sigma_b_m();
  p.min_confidence = c.min_confidence();
  p.alpha_from_confidence = c.alpha_mode() == config::FusionConfig::CONFIDENCE;
  p.alpha_constant = c.alpha_constant();
  p.confidence_sigma_ref_m = c.confidence_sigma_ref_m();
  return p;
}

double ConfidenceFromStd(double sigma_m, double sigma_ref_m) {
  DTD3_CHECK(sigma_m >= 0 && sigma_ref_m > 0) << "sigma " << sigma_m << ", ref " << sigma_ref_m;
  return std::exp(-sigma_m / sigma_ref_m);
}

FusedPrediction FusePrediction(const PagKalmanFilter& filter, env::Vec2 p_net, double confidence,
                               const FusionParams& params) {
  DTD3_CHECK(std::isfinite(confidence) && confidence >= 0 && confidence <= 1) << "confidence " << confidence;
  DTD3_CHECK(params.min_confidence > 0 && params.min_confidence <= 1 && params.sigma_b_m > 0)
      << "min_confidence " << params.min_confidence << ", sigma_b_m " << params.sigma_b_m;
  FusedPrediction out;
  out.confidence = confidence;
  StateEstimate ahead = filter.PredictAhead(params.horizon_steps);
  const double k = 1.0 / std::max(confidence, params.min_confidence);
  const double std_m = params.sigma_b_m * k;
  out.pseudo_update = filter.PseudoUpdate(p_net, std_m * std_m * Eigen::Matrix2d::Identity(), &ahead);
  out.p_kf = ahead.position();
  out.alpha = params.alpha_from_confidence ? confidence : params.alpha_constant;
  out.fused = out.alpha * p_net + (1.0 - out.alpha) * out.p_kf;
  return out;
}

Extrapolation FilterExtrapolation(const PagKalmanFilter& filter, const FusionParams& params) {
  const StateEstimate ahead = filter.PredictAhead(params.horizon_steps);
  return {ahead.position(), ConfidenceFromStd(ahead.position_std_m(), params.confidence_sigma_ref_m)};
}

}  // namespace dtd3::perception
