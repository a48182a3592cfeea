// TrackEstimate: what a perception front end believes about one track, for
// pictures and analysis. No behaviour here.
#ifndef DTD3_COMMON_ENV_TRACK_ESTIMATE_H_
#define DTD3_COMMON_ENV_TRACK_ESTIMATE_H_

#include "common/env/types.h"

namespace dtd3::env {

// What a perception front end believes about one track after a frame: the
// filter's position estimate and, when the state has a future block, the
// predicted position fusion.horizon_steps ahead with its confidence in
// [0, 1]. For pictures (dtd3 eval --render) and analysis.
struct TrackEstimate {
  int track_id = 0;
  Vec2 estimate;  // m, world frame
  bool has_prediction = false;
  Vec2 predicted;  // m, world frame; valid when has_prediction
  double confidence = 0.0;
};

}  // namespace dtd3::env

#endif  // DTD3_COMMON_ENV_TRACK_ESTIMATE_H_
