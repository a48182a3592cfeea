// The UAV's body frame and the slot writers of the EGOCENTRIC observation
// block (docs/TRAINING.md "Observation layouts"), shared by
// env::BuildObservation (raw reports) and the perception pipeline (filter
// estimates), so both write the block the same way.
#ifndef DTD3_COMMON_ENV_BODY_FRAME_H_
#define DTD3_COMMON_ENV_BODY_FRAME_H_

#include <algorithm>
#include <cmath>

#include "common/env/geometry.h"
#include "common/env/types.h"

namespace dtd3::env {

// World -> body frame of a UAV with heading `heading_rad`: x along the
// heading, y to its left.
struct BodyFrame {
  explicit BodyFrame(double heading_rad) : cos_h(std::cos(heading_rad)), sin_h(std::sin(heading_rad)) {}
  void Rotate(Vec2 w, float* out) const {
    out[0] = static_cast<float>(cos_h * w.x + sin_h * w.y);
    out[1] = static_cast<float>(-sin_h * w.x + cos_h * w.y);
  }
  double cos_h, sin_h;
};

// 3 values: the unit bearing of `r` (from the UAV to a centre) in the body
// frame, then the proximity exp(-gap / kEgoProximityScaleM) of a surface
// `radius_m` around that centre, `uav_radius_m` included in the gap.
inline void WriteEgoBearingProximity(const BodyFrame& body, Vec2 r, double radius_m, double uav_radius_m, float* out) {
  const double d = Length(r);
  body.Rotate(d > 0.0 ? (1.0 / d) * r : Vec2{}, out);
  const double gap = std::max(d - radius_m - uav_radius_m, 0.0);
  out[2] = static_cast<float>(std::exp(-gap / kEgoProximityScaleM));
}

// kEgoDynamicStride values of one threat slot: bearing and proximity of a
// threat at `r` from the UAV, then `rel_vel_mps` (its velocity minus the
// UAV's) * `inv_vmax` in the body frame.
inline void WriteEgoThreatSlot(const BodyFrame& body, Vec2 r, Vec2 rel_vel_mps, double threat_radius_m,
                               double uav_radius_m, double inv_vmax, float* out) {
  WriteEgoBearingProximity(body, r, threat_radius_m, uav_radius_m, out);
  body.Rotate(inv_vmax * rel_vel_mps, out + 3);
}

}  // namespace dtd3::env

#endif  // DTD3_COMMON_ENV_BODY_FRAME_H_
