// MpcPlanner: sampling-based model-predictive control, the strong classical
// planner of the results table (`dtd3 eval --policy mpc`).
//
// Every decision, for each environment copy: estimate the UAV's state and
// the threats' from the observation; roll out mpc.samples candidate action
// sequences of mpc.horizon_steps steps with the UAV's exact unicycle model
// (env eq. 1: position from the old speed and heading, then speed clipped to
// [v_min, v_max], heading + a_w w_max dt), static obstacles fixed, threats
// extrapolated at constant velocity, except a threat that the track filter
// believes hunts (its PURSUIT or INTERCEPT model probability above
// mpc.hunting_model_threshold; 1 disables this): that one is predicted with
// its hunting model, steering (max speed, max acceleration of the env's
// threat config) at the rolled-out UAV. Threat discs are padded by
// mpc.threat_pad_m + threat_pad_growth_mps x time + threat_pad_sigmas x the
// track's position (+ time x velocity) std. Each sequence is scored
// (MpcConfig: goal distance and heading error left at the horizon, a penalty
// for a predicted collision or exit from the arena shrunk by wall_margin_m,
// soft costs near padded obstacle discs and in the wall band, all discounted
// per step); apply the first action of
// the cheapest and keep it, shifted by one step, as the next decision's warm
// start. Iteration 0 samples the warm start, structured candidates (constant
// controls, "turn to the goal" at heading offsets, "flee the nearest
// threat") and AR(1)-correlated perturbations of the warm start; iteration
// i > 0 perturbs the best sequence so far with a smaller std.
//
// What it sees (policy "mpc"): only the observation, exactly what a learned
// policy gets. With env.observation PAPER (the paper's noisy 29 values) it
// estimates what the layout hides; with WITH_HEADING_AND_RADII it reads the
// heading and the static radii from the 5 extra values instead, and the rest
// is the same. Per copy it keeps
//   - a TrackFilter over the dynamic slots (positions, velocities, regime);
//   - its speed and heading, dead-reckoned from its own actions (the episode
//     starts at speed 0; actions are assumed to be applied unchanged, as in
//     `dtd3 eval`): the speed exactly, the heading up to the unknown initial
//     heading psi0, estimated by a circular mean of (observed velocity
//     direction - turned angle) weighted by speed^2 / sensor variance, with a
//     prior at the goal direction (the env draws psi0 within 30 degrees of
//     it); a dead-reckoned speed that disagrees with the observed one by
//     more than kSpeedResyncMps is replaced by the observation;
//   - the static obstacles as observed each tick, with the radius
//     mpc.static_radius_m (0 = env.static_radius_max_m) when the layout has
//     no radii: the default is the conservative bound.
// Episode starts come from BeginEpisode; as a fallback a copy whose goal
// position changes is treated as a new episode too. Plain Act means row i is
// copy i. Sampling noise is seeded from mpc.seed and the episode's first
// observation, so results do not depend on how many copies run at once.
//
// Oracle (policy "mpc-oracle", an upper bound, not deployable): the same
// optimiser fed with the simulator's ground truth through
// AttachGroundTruth: true UAV position, speed and heading, true threat
// positions, velocities, radii and intents (which pick the hunting model),
// true static positions and radii.
//
// Cost: O(iterations x samples x horizon x obstacles) per decision (about
// 0.2-0.4 ms with the defaults on one core); no allocation in Act once every
// copy has been seen (buffers are sized in the constructor, per-copy state
// when a copy id first appears). Not thread-safe.
// Errors are DTD3_CHECKs: a bad MpcConfig (the config validator rejects
// them first), the oracle acting without ground truth or on a copy id
// outside it.
#ifndef DTD3_COMMON_PLANNERS_MPC_PLANNER_H_
#define DTD3_COMMON_PLANNERS_MPC_PLANNER_H_

#include <string>
#include <vector>

#include "common/env/rng.h"
#include "common/env/types.h"
#include "common/planners/track_filter.h"
#include "common/policy/batch_policy.h"
#include "idl/config.pb.h"

namespace dtd3::planners {

// What the planner currently believes about one copy (tests, debugging).
struct MpcCopyEstimate {
  bool known = false;  // the copy has been seen
  int steps = 0;       // decisions since the copy's episode began
  env::Vec2 pos;       // m
  double speed_mps = 0.0;
  double heading_rad = 0.0;
  int tracks = 0;  // live threat tracks
  bool warm_start = false;
};

class MpcPlanner : public policy::BatchPolicy {
 public:
  static constexpr double kSpeedResyncMps = 0.5;

  enum class Mode { kObservation, kOracle };

  MpcPlanner(const config::EnvConfig& env, const config::MpcConfig& mpc, Mode mode = Mode::kObservation);

  std::string name() const override { return mode_ == Mode::kOracle ? "mpc-oracle" : "mpc"; }
  int obs_dim() const override;
  int act_dim() const override;
  void Act(const float* obs, int n, float* actions) override;
  void ActCopies(const float* obs, const int* copies, int n, float* actions) override;
  void BeginEpisode(int copy) override;
  // Redoes the dead reckoning of the last decision of copies 0..n-1 with
  // the executed actions (the MPC as a teacher of another policy).
  void ObserveExecutedActions(const float* actions, int n) override;
  void AttachGroundTruth(const env::UavEnv* copies, int num_copies) override;

  MpcCopyEstimate estimate(int copy) const;
  // The copy's threat tracks (observation mode; empty for the oracle). The
  // copy must have been seen.
  const TrackFilter& tracks(int copy) const { return copies_.at(copy).tracks; }

 private:
  static constexpr int kMaxStatics = env::kStaticSlots;
  static constexpr int kMaxThreats = env::kDynamicSlots;

  // The state one plan starts from.
  struct World {
    double x = 0, y = 0, v = 0, psi = 0;  // UAV
    double gx = 0, gy = 0;                // goal
    int num_statics = 0, num_threats = 0;
    double sx[kMaxStatics], sy[kMaxStatics], sr[kMaxStatics];  // sr: uav + static radius
    double tx[kMaxThreats], ty[kMaxThreats], tvx[kMaxThreats], tvy[kMaxThreats], tr[kMaxThreats];
    double tsp[kMaxThreats], tsv[kMaxThreats];  // position (m) and velocity (m/s) std of the estimate
    int tmodel[kMaxThreats];                    // TrackModel used to predict the threat
  };

  struct CopyState {
    bool fresh = true;  // the next row starts an episode
    int steps = 0;
    float goal[2] = {0, 0};
    double speed_mps = 0.0;
    double turned_rad = 0.0;              // sum of commanded turns since the start
    double speed_before = 0.0, turned_before = 0.0;  // both before the last decision's dead reckoning
    bool decided = false;                            // a decision since the episode began
    double prior_c = 0.0, prior_s = 0.0;  // psi0 prior (weighted unit vector)
    double ev_c = 0.0, ev_s = 0.0;        // psi0 evidence (forgetting)
    env::Vec2 pos;
    double heading_rad = 0.0;
    TrackFilter tracks;
    TrackContext context;  // the UAV's state when the last observation was taken
    env::Rng rng;
    std::vector<float> warm;  // [horizon, 2]
    bool has_warm = false;
  };

  CopyState& Copy(int copy);
  void StartEpisode(const float* obs, CopyState* s);
  void Observe(const float* obs, CopyState* s, World* w);
  void ObserveTruth(const env::UavEnv& truth, World* w);
  void Plan(const World& w, CopyState* s, float* action);
  void ActOne(const float* obs, int copy, float* action);
  // speed_mps and turned_rad from speed_before / turned_before and `action`.
  void DeadReckon(const float* action, CopyState* s) const;
  // Fills candidate `k` (a [horizon, 2] sequence) by following a heading
  // (goal bearing + offset, or away from a point) at full acceleration.
  void HeadingCandidate(const World& w, double offset_rad, bool flee, double fx, double fy, float* seq) const;
  void Perturb(const float* center, double scale, env::Rng* rng, float* seq) const;
  double Rollout(const World& w, const float* seq) const;

  config::EnvConfig env_;
  config::MpcConfig mpc_;
  Mode mode_;
  TrackFilterParams track_params_;
  int horizon_;
  double dt_, arena_, v_min_, v_max_, u_max_, w_max_, goal_radius_, uav_radius_, threat_radius_, static_radius_;
  double threat_speed_, threat_accel_, threat_lead_s_;  // hunting models
  double vel_std_mps_;
  int obs_dim_;    // env::ObservationDim(env)
  bool extended_;  // the layout carries the heading and the static radii
  std::vector<CopyState> copies_;
  const env::UavEnv* truth_ = nullptr;
  int num_truth_ = 0;
  // Per-decision scratch, shared by the copies (sized in the constructor).
  std::vector<float> seqs_;  // [samples, horizon, 2]
  std::vector<float> best_;  // [horizon, 2]
};

}  // namespace dtd3::planners

#endif  // DTD3_COMMON_PLANNERS_MPC_PLANNER_H_
