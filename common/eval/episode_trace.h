// EpisodeTrace: what one evaluated episode looked like, for pictures.
#ifndef DTD3_COMMON_EVAL_EPISODE_TRACE_H_
#define DTD3_COMMON_EVAL_EPISODE_TRACE_H_

#include <cstdint>
#include <vector>

#include "common/env/track_estimate.h"
#include "common/env/types.h"

namespace dtd3::eval {

struct EpisodeTrace {
  uint64_t seed = 0;
  int episode = 0;
  env::Vec2 goal;
  std::vector<env::StaticObstacle> statics;
  double threat_radius_m = 0.0;
  std::vector<env::Vec2> uav;                   // true positions, reset state first
  std::vector<std::vector<env::Vec2>> threats;  // [threat][step]
  // What the policy's perception front end believed, when it has one
  // (BatchPolicy::TrackEstimates): estimates[t] are the tracks after the
  // frame of step t (the frame uav[t] was observed in); empty otherwise.
  std::vector<std::vector<env::TrackEstimate>> estimates;
  env::EpisodeMetrics metrics;
};

}  // namespace dtd3::eval

#endif  // DTD3_COMMON_EVAL_EPISODE_TRACE_H_
