// BuildObservation and ObservationHistory (declared in uav_env.h).
#include <algorithm>
#include <cmath>

#include "common/env/body_frame.h"
#include "common/env/geometry.h"
#include "common/env/uav_env.h"
#include "common/util/check.h"

namespace dtd3::env {
namespace {

// Indices of the (at most) K points nearest to `origin`, nearest first; ties
// keep index order. Returns how many were found. O(n K), no allocation.
template <int K, typename PosFn>
int NearestK(int n, PosFn pos, Vec2 origin, int* idx) {
  double d2[K];
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const Vec2 r = pos(i) - origin;
    const double d = Dot(r, r);
    int j;
    if (m < K) {
      j = m++;
    } else if (d < d2[K - 1]) {
      j = K - 1;
    } else {
      continue;
    }
    while (j > 0 && d2[j - 1] > d) {
      d2[j] = d2[j - 1];
      idx[j] = idx[j - 1];
      --j;
    }
    d2[j] = d;
    idx[j] = i;
  }
  return m;
}

}  // namespace

int ObservationDim(const config::EnvConfig& config) {
  switch (config.observation()) {
    case config::EnvConfig::WITH_HEADING_AND_RADII:
      return kObsDimWithHeadingAndRadii;
    case config::EnvConfig::EGOCENTRIC:
      return kObsDimEgocentric;
    default:
      return kObsDim;
  }
}

void ObservationHistory::Reset(int num_tracks) {
  last_pos.assign(num_tracks, Vec2{});
  prev_pos.assign(num_tracks, Vec2{});
  prev2_pos.assign(num_tracks, Vec2{});
  count.assign(num_tracks, 0);
}

void BuildObservation(const config::EnvConfig& config, Vec2 goal, const SensorFrame& frame, ObservationHistory* history,
                      float* obs) {
  const double inv_arena = 1.0 / config.arena_size_m();
  const double inv_vmax = 1.0 / config.v_max_mps();
  const float sentinel = static_cast<float>(config.sentinel());
  const Vec2 p = frame.uav_pos;

  obs[kObsUavPos + 0] = static_cast<float>(p.x * inv_arena);
  obs[kObsUavPos + 1] = static_cast<float>(p.y * inv_arena);
  obs[kObsUavVel + 0] = static_cast<float>(frame.uav_vel.x * inv_vmax);
  obs[kObsUavVel + 1] = static_cast<float>(frame.uav_vel.y * inv_vmax);
  obs[kObsGoalPos + 0] = static_cast<float>(goal.x * inv_arena);
  obs[kObsGoalPos + 1] = static_cast<float>(goal.y * inv_arena);
  const Vec2 to_goal = goal - p;
  const double goal_dist = Length(to_goal);
  obs[kObsGoalDist] = static_cast<float>(goal_dist * inv_arena);
  const double inv_goal_dist = goal_dist > 0.0 ? 1.0 / goal_dist : 0.0;
  obs[kObsGoalDir + 0] = static_cast<float>(to_goal.x * inv_goal_dist);
  obs[kObsGoalDir + 1] = static_cast<float>(to_goal.y * inv_goal_dist);

  const bool egocentric = config.observation() == config::EnvConfig::EGOCENTRIC;
  const bool extended = egocentric || config.observation() == config::EnvConfig::WITH_HEADING_AND_RADII;
  const BodyFrame body(frame.uav_heading_rad);
  int idx[std::max(kStaticSlots, kDynamicSlots)];
  const int n_static = NearestK<kStaticSlots>(
      static_cast<int>(frame.static_pos.size()), [&](int i) { return frame.static_pos[i]; }, p, idx);
  for (int k = 0; k < kStaticSlots; ++k) {
    float* slot = obs + kObsStatic + 2 * k;
    if (k < n_static) {
      const Vec2 r = frame.static_pos[idx[k]] - p;
      slot[0] = static_cast<float>(r.x * inv_arena);
      slot[1] = static_cast<float>(r.y * inv_arena);
    } else {
      slot[0] = slot[1] = sentinel;
    }
    if (extended) {
      obs[kObsStaticRadius + k] = k < n_static ? static_cast<float>(frame.static_radius_m[idx[k]] * inv_arena) : 0.0f;
    }
    if (egocentric) {
      float* ego = obs + kObsEgoStatic + kEgoStaticStride * k;
      if (k < n_static) {
        WriteEgoBearingProximity(body, frame.static_pos[idx[k]] - p, frame.static_radius_m[idx[k]],
                                 config.uav_radius_m(), ego);
      } else {
        ego[0] = ego[1] = ego[2] = 0.0f;
      }
    }
  }
  if (extended) {
    obs[kObsHeading + 0] = static_cast<float>(body.cos_h);
    obs[kObsHeading + 1] = static_cast<float>(body.sin_h);
  }
  if (egocentric) {
    body.Rotate(inv_goal_dist * to_goal, obs + kObsEgoGoalDir);
    body.Rotate(inv_vmax * frame.uav_vel, obs + kObsEgoVel);
  }

  if (history != nullptr) {
    for (const TrackReport& report : frame.tracks) {
      const int id = report.track_id;
      DTD3_CHECK(id >= 0 && id < static_cast<int>(history->count.size())) << "track id outside the observation history";
      history->prev2_pos[id] = history->prev_pos[id];
      history->prev_pos[id] = history->last_pos[id];
      history->last_pos[id] = report.pos;
      history->count[id] = std::min(history->count[id] + 1, 3);
    }
  }

  const int n_dyn = NearestK<kDynamicSlots>(
      static_cast<int>(frame.tracks.size()), [&](int i) { return frame.tracks[i].pos; }, p, idx);
  for (int k = 0; k < kDynamicSlots; ++k) {
    float* slot = obs + kObsDynamic + 2 * k;
    if (k < n_dyn) {
      const Vec2 r = frame.tracks[idx[k]].pos - p;
      slot[0] = static_cast<float>(r.x * inv_arena);
      slot[1] = static_cast<float>(r.y * inv_arena);
    } else {
      slot[0] = slot[1] = sentinel;
    }
    if (egocentric) {
      float* ego = obs + kObsEgoDynamic + kEgoDynamicStride * k;
      if (k < n_dyn) {
        // The track's velocity over its last two steps (one while it has
        // only two reports), relative to the UAV's own; 0 until known.
        Vec2 rel_vel;
        if (history != nullptr) {
          const int id = frame.tracks[idx[k]].track_id;
          const int n = history->count[id];
          if (n >= 2) {
            const Vec2 track_vel = n >= 3 ? (0.5 / config.dt_s()) * (history->last_pos[id] - history->prev2_pos[id])
                                          : (1.0 / config.dt_s()) * (history->last_pos[id] - history->prev_pos[id]);
            rel_vel = track_vel - frame.uav_vel;
          }
        }
        WriteEgoThreatSlot(body, frame.tracks[idx[k]].pos - p, rel_vel, config.threat().radius_m(),
                           config.uav_radius_m(), inv_vmax, ego);
      } else {
        for (int i = 0; i < kEgoDynamicStride; ++i) ego[i] = 0.0f;
      }
    }
  }

  Vec2 vel, acc;
  if (n_dyn > 0 && history != nullptr) {
    const int id = frame.tracks[idx[0]].track_id;
    const double inv_dt = 1.0 / config.dt_s();
    const Vec2 last = history->last_pos[id], prev = history->prev_pos[id];
    if (history->count[id] >= 2) vel = inv_dt * (last - prev);
    if (history->count[id] >= 3) {
      acc = (inv_dt * inv_dt) * (last - 2.0 * prev + history->prev2_pos[id]);
    }
  }
  const double inv_umax = 1.0 / config.u_max_mps2();
  obs[kObsNearestVelAcc + 0] = static_cast<float>(vel.x * inv_vmax);
  obs[kObsNearestVelAcc + 1] = static_cast<float>(vel.y * inv_vmax);
  obs[kObsNearestVelAcc + 2] = static_cast<float>(acc.x * inv_umax);
  obs[kObsNearestVelAcc + 3] = static_cast<float>(acc.y * inv_umax);
}

}  // namespace dtd3::env
