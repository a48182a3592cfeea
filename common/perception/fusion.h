// Fusion of a network's predicted future position with a track's PAG-KF
// (paper eq. 11-12, docs/PERCEPTION.md).
//
// FusePrediction, for a prediction p_net of the track's position h steps
// ahead with confidence c in [0, 1]:
//   1. the filter's estimate is propagated h steps (PredictAhead; the
//      filter itself is unchanged);
//   2. p_net is a pseudo-measurement of that propagated position with
//      R = (sigma_b k)^2 I,  k = 1 / max(c, c_min),
//      so a fully confident prediction has std sigma_b and the std grows as
//      1 / c down to c_min; it goes through the filter's gate (a prediction
//      far outside the propagated uncertainty is shrunk like an outlier).
//      The updated position is p_kf;
//   3. s' = alpha p_net + (1 - alpha) p_kf, alpha = c (AlphaMode CONFIDENCE)
//      or alpha_constant (CONSTANT).
//
// FilterExtrapolation, the fallback without a predictor: the position
// propagated h steps, with confidence c = exp(-sigma_h / sigma_ref), where
// sigma_h = sqrt(trace(P_pos,h) / 2) is the per-axis RMS std of that
// propagated position and sigma_ref = confidence_sigma_ref_m (the same form
// as the predictor's confidence from its variance).
//
// Pure functions of their arguments: thread-safe, O(h), no allocation. Bad
// arguments (c outside [0, 1] or not finite, h < 0) are check failures: they
// come from code in this process, not from outside.
#ifndef DTD3_COMMON_PERCEPTION_FUSION_H_
#define DTD3_COMMON_PERCEPTION_FUSION_H_

#include "common/env/types.h"
#include "common/perception/pag_kf.h"
#include "idl/config.pb.h"

namespace dtd3::perception {

struct FusionParams {
  int horizon_steps = 4;  // h
  double sigma_b_m = 1.0;
  double min_confidence = 0.05;  // c_min, in (0, 1]
  bool alpha_from_confidence = true;
  double alpha_constant = 0.5;
  double confidence_sigma_ref_m = 2.0;

  static FusionParams FromConfig(const config::FusionConfig& config);
};

struct FusedPrediction {
  env::Vec2 fused;     // s'
  env::Vec2 p_kf;      // the filter's position after the pseudo-measurement
  double alpha = 0.0;  // weight of p_net in s'
  double confidence = 0.0;
  UpdateInfo pseudo_update;  // the gate's verdict on p_net
};

// Steps 1-3 of the header comment for the filter's current estimate.
FusedPrediction FusePrediction(const PagKalmanFilter& filter, env::Vec2 p_net, double confidence,
                               const FusionParams& params);

struct Extrapolation {
  env::Vec2 position;
  double confidence = 0.0;
};

// The fallback of the header comment.
Extrapolation FilterExtrapolation(const PagKalmanFilter& filter, const FusionParams& params);

// exp(-sigma_m / sigma_ref_m): 1 for a certain position, falling with its std.
double ConfidenceFromStd(double sigma_m, double sigma_ref_m);

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_FUSION_H_
