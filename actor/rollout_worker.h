// RolloutWorker: the transport-free core of an actor.
//
// Data path of one Tick:
//   K states -> one batched policy call (during warm-up: the warm-up policy
//   on the raw observations, or uniform random actions)
//   -> + Gaussian exploration noise, clip -> VecEnv::Step (auto-reset)
//      (a policy that samples its own exploration, samples_exploration(),
//      is called through Sample with K x act_dim standard normal draws from
//      the worker's generator instead, and gets no exploration noise; the
//      warm-up policy still does)
//   -> one pipeline call for all K copies: each copy's next observation and
//      sensor frame (for an ended episode: its final observation and final
//      frame), giving the K next states s'
//   -> if episodes ended: one more pipeline call for just those copies, with
//      the first observation and frame of their new episodes flagged as
//      episode starts, giving their new current states
//   -> each copy's step enters its n-step window (n = agent.n_step)
//   -> a full window, or every entry of an ended episode's window, becomes a
//      transition record (s_t, a_t, sum_k g^k r_t+k, sum_k g^k c_t+k, s_t+m,
//      terminated, truncated) appended to the outgoing buffer
//   -> finished episodes' metrics queued.
// With n = 1 a record is the plain one-step transition.
// Mixture (actor.mixture non-empty): every episode of every copy plays one
// scenario's obstacle counts, drawn by the ScenarioSampler, which hears
// every finished episode's outcome.
// Curriculum (actor.threat_curriculum_steps = X > 0): an episode that starts
// after this worker's first s env steps has each configured threat with
// probability min(1, s / X), so the policy first learns to reach the goal
// and then to evade more and more threats.
// Pending transitions are kept record by record in a preallocated buffer and
// handed out as struct-of-arrays batches in the wire layout of
// common/dds/layout.h; no allocation per transition.
// Not thread-safe: the actor service calls everything from one thread, and
// swaps policy weights only between ticks.
#ifndef DTD3_ACTOR_ROLLOUT_WORKER_H_
#define DTD3_ACTOR_ROLLOUT_WORKER_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "actor/scenario_sampler.h"
#include "common/dds/layout.h"
#include "common/env/vec_env.h"
#include "common/perception/observation_pipeline.h"
#include "common/policy/batch_policy.h"
#include "idl/config.pb.h"

namespace dtd3::actor {

class RolloutWorker {
 public:
  // `policy` and `pipeline` are borrowed and must outlive the worker;
  // pipeline->obs_dim() must equal env::ObservationDim(env) and
  // policy->obs_dim() pipeline->state_dim(). The pipeline sees copies 0..K-1.
  // `n_step` >= 1 and `gamma` (agent.n_step, agent.gamma) shape the records.
  // `warmup` (borrowed, may be null = uniform random actions) acts during
  // the first actor.warmup_steps env steps, on the raw observations; it is
  // told BeginEpisode(copy) whenever a copy starts an episode.
  // `teacher` (borrowed; null: no labelling, and the layout has no teacher
  // block whatever actor.teacher_fraction says; the actor service passes
  // one iff the fraction is > 0, as policy::TransitionLayoutFor expects) is run on
  // the raw observations of copies 0..round(fraction K)-1 every tick (DAgger
  // labelling); its actions go into each record's teacher block (layout's
  // expert_dim), never to the environment. Told BeginEpisode like `warmup`.
  RolloutWorker(const config::EnvConfig& env, const config::ActorConfig& actor, policy::BatchPolicy* policy,
                perception::ObservationPipeline* pipeline, int n_step = 1, double gamma = 0.99,
                policy::BatchPolicy* warmup = nullptr, policy::BatchPolicy* teacher = nullptr);

  // One step of every copy. Costs one policy call and K env steps.
  void Tick();

  // What a collision adds to the cost of the step it ends, in the records
  // (agent.collision_cost_horizon: CollisionCostToGo); 0 by default. Episode
  // metrics keep the environment's cost.
  void set_collision_extra_cost(double extra) { collision_extra_cost_ = extra; }
  // gamma + ... + gamma^(H-1): the cost after the collision step of H unsafe
  // steps (0 for H <= 1).
  static double CollisionCostToGo(int horizon, double gamma);

  dds::TransitionLayout layout() const { return layout_; }
  // Number of complete records waiting.
  int pending() const { return pending_; }
  // Moves up to `max_count` waiting transitions, oldest first, into `data`
  // and `flags` (resized) in the wire layout; returns how many were moved.
  int TakeBatch(int max_count, std::vector<float>* data, std::vector<uint8_t>* flags);
  // Episodes finished since the last call.
  std::vector<env::EpisodeMetrics> TakeEpisodes();

  // The copies and the results of the last Tick (K entries), for observers
  // such as the ATREM sample collector; after construction the copies hold
  // their first episodes and the results are all default (running).
  const env::VecEnv& envs() const { return vec_; }
  const env::StepResult* last_results() const { return results_.data(); }

  // The scenario mixture (actor.mixture; empty without one).
  const ScenarioSampler& mixture() const { return mixture_; }
  // The mixture scenario copy i's current episode plays (-1 without a mixture).
  int scenario(int i) const { return mixture_.empty() ? -1 : scenario_[i]; }

  int64_t env_steps() const { return env_steps_; }
  int64_t episodes() const { return episodes_; }
  int num_envs() const { return vec_.size(); }

 private:
  double Gaussian();
  // Appends the oldest entry of copy i's window as a record bootstrapping
  // from `next_state`, and drops it from the window.
  void EmitOldest(int i, const float* next_state, bool terminated, bool truncated);
  float* WindowSlot(int i, int k) { return window_.data() + (static_cast<size_t>(i) * n_step_ + k) * window_stride(); }
  int window_stride() const { return layout_.RowOffset(dds::Field::next_obs); }  // s a(+teacher) r c

  config::ActorConfig actor_;
  env::VecEnv vec_;
  policy::BatchPolicy* policy_;
  perception::ObservationPipeline* pipeline_;
  policy::BatchPolicy* warmup_;
  policy::BatchPolicy* teacher_;  // null: no teacher
  dds::TransitionLayout layout_;
  int k_;
  int labelled_;                          // copies 0..labelled_-1 get the teacher's action
  std::vector<float> teacher_actions_;    // [labelled_, kActDim]
  // Mixture: each copy's current and next episode's scenario. A copy's
  // next counts are set as soon as its episode starts, because VecEnv
  // resets a finished copy inside Step.
  ScenarioSampler mixture_;
  std::vector<int> scenario_, next_scenario_;
  void DrawNextScenario(int i);
  std::vector<float> obs_, next_obs_, final_obs_;  // [K, env::ObservationDim]
  std::vector<float> state_, next_state_;          // [K, state_dim]
  std::vector<env::SensorFrame> final_frames_;     // [K], rows of ended episodes
  // Pipeline rows (preallocated for K): all copies, then the restarted ones.
  std::vector<int> row_copies_, restart_copies_, restart_row_;
  std::vector<const env::SensorFrame*> row_frames_, restart_frames_;
  std::vector<uint8_t> no_starts_, all_starts_;
  std::vector<float> row_obs_, restart_obs_;  // [K, ObservationDim]
  std::vector<float> restart_states_;         // [K, state_dim]
  std::vector<float> actions_;                // [K, kActDim]
  const bool policy_samples_;                 // policy_->samples_exploration()
  std::vector<float> normals_;                // [K, kActDim] if policy_samples_, else empty
  std::vector<env::StepResult> results_;
  std::vector<env::EpisodeMetrics> finished_;
  std::vector<env::EpisodeMetrics> episodes_out_;
  // Pending records, one row each (TransitionLayout::RowOffset): s a r c s'
  // terminated truncated.
  int record_stride() const { return layout_.row_floats(); }
  std::vector<float> records_;
  int pending_ = 0;
  int64_t env_steps_ = 0;
  int64_t episodes_ = 0;
  uint64_t rng_state_;
  // n-step windows: [K, n, s a r c], ring buffers starting at head_[i].
  const int n_step_;
  double collision_extra_cost_ = 0.0;
  const double gamma_;
  std::vector<float> window_;
  std::vector<int> head_, count_;
};

}  // namespace dtd3::actor

#endif  // DTD3_ACTOR_ROLLOUT_WORKER_H_
