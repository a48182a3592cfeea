// The sensor model: what the UAV perceives each step.
//
// Dynamic obstacles: a report per threat (stable track id) with Gaussian
// position noise whose std follows a two-state Markov regime (calm_std_m /
// storm_std_m, one global regime, switching per step with p_calm_to_storm /
// p_storm_to_calm); with probability outlier_prob a report is replaced by an
// outlier uniformly outlier_min_m..outlier_max_m from the true position in a
// uniformly random direction (TrackReport::outlier = true). Static obstacles
// get static_std_m noise, the UAV's own position and velocity self_pos_std_m
// and self_vel_std_mps, redrawn every step. noise: OFF gives exact values, no
// outliers, and draws no random numbers.
#ifndef DTD3_COMMON_ENV_SENSOR_H_
#define DTD3_COMMON_ENV_SENSOR_H_

#include <vector>

#include "common/env/rng.h"
#include "common/env/types.h"
#include "idl/config.pb.h"

namespace dtd3::env {

struct SensorParams {
  bool noise_on = true;
  double calm_std_m = 0.0;
  double storm_std_m = 0.0;
  double p_calm_to_storm = 0.0;
  double p_storm_to_calm = 0.0;
  double outlier_prob = 0.0;
  double outlier_min_m = 0.0;
  double outlier_max_m = 0.0;
  double static_std_m = 0.0;
  double self_pos_std_m = 0.0;
  double self_vel_std_mps = 0.0;

  static SensorParams FromConfig(const config::EnvConfig& config);
};

// Regime at the start of an episode, drawn from the chain's stationary
// distribution (storm with p_cs / (p_cs + p_sc); calm if both are 0).
bool InitialStorm(const SensorParams& params, Rng* rng);

// One Markov transition of the regime.
bool NextStorm(const SensorParams& params, bool storm, Rng* rng);

// Fills `frame` (resized to the obstacle counts; no allocation when the
// counts are unchanged) for the regime already in frame->storm.
void SampleSensorFrame(const SensorParams& params, const UavState& uav, const std::vector<StaticObstacle>& statics,
                       const std::vector<Threat>& threats, Rng* rng, SensorFrame* frame);

}  // namespace dtd3::env

#endif  // DTD3_COMMON_ENV_SENSOR_H_
