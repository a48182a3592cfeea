// Small inline 2-D helpers for the simulator's hot loop (Norm in types.h uses
// std::hypot, which is overflow-safe but several times slower).
#ifndef DTD3_COMMON_ENV_GEOMETRY_H_
#define DTD3_COMMON_ENV_GEOMETRY_H_

#include <algorithm>
#include <cmath>

#include "common/env/types.h"

namespace dtd3::env {

inline constexpr double kPi = 3.14159265358979323846;

inline double Dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double Length(Vec2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }
inline double Distance(Vec2 a, Vec2 b) { return Length(a - b); }

// `a` scaled to length at most `max_len`.
inline Vec2 ClampLength(Vec2 a, double max_len) {
  const double len2 = Dot(a, a);
  if (len2 <= max_len * max_len) return a;
  return (max_len / std::sqrt(len2)) * a;
}

// Vector of length `len` from `from` towards `to`; zero if they coincide.
inline Vec2 Towards(Vec2 from, Vec2 to, double len) {
  const Vec2 d = to - from;
  const double n = Length(d);
  if (n <= 0.0) return {};
  return (len / n) * d;
}

// Angle wrapped to (-pi, pi].
inline double WrapAngle(double a) {
  if (a > -kPi && a <= kPi) return a;
  a = std::remainder(a, 2.0 * kPi);  // [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

// Interception time of a pursuer of speed `s` at relative position `r` (UAV
// minus threat) against a UAV moving at `v`; `cap` if there is none.
inline double InterceptTime(Vec2 r, Vec2 v, double s, double cap) {
  const double a = Dot(v, v) - s * s;
  const double b = 2.0 * Dot(r, v);
  const double c = Dot(r, r);
  double t = cap;
  if (std::fabs(a) < 1e-12) {
    if (b < 0.0) t = -c / b;
  } else {
    const double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      const double sq = std::sqrt(disc);
      const double t1 = (-b - sq) / (2.0 * a);
      const double t2 = (-b + sq) / (2.0 * a);
      const double lo = std::min(t1, t2), hi = std::max(t1, t2);
      if (lo > 0.0) {
        t = lo;
      } else if (hi > 0.0) {
        t = hi;
      }
    }
  }
  return std::min(t, cap);
}

}  // namespace dtd3::env

#endif  // DTD3_COMMON_ENV_GEOMETRY_H_
