// BatchPolicy: maps a batch of observations to a batch of actions in
// [-1, 1]^act_dim with one call (one batched forward per tick, never one
// call per environment copy). Used by `dtd3 eval` and by actors.
//
// Stateful policies (planners that filter what they observe over time) need
// to know which environment copy each row is and when a copy starts a new
// episode. A caller stepping copies 0..k-1 calls BeginEpisode(copy) after the
// copy resets, then ActCopies with the copies' ids; plain Act means row i is
// copy i. Stateless policies override Act only: the defaults forward to it
// and ignore the rest, so they behave exactly as before.
//
// Policies that run a perception front end (PipelinePolicy) also need the
// sensor frames the rows were built from: a caller that has them calls
// ObserveSensorFrames before each act call. These are the sensor's noisy
// reports, what a deployed UAV has, not ground truth.
//
// Stochastic policies that explore by sampling their own action
// distribution (SAC's tanh-Gaussian) say so with samples_exploration(): an
// actor then calls Sample with standard normal draws from its own
// generator, and adds no exploration noise of its own. Act stays the
// deterministic (evaluation) action. Every other policy keeps the defaults
// (false; calling Sample is a bug), and actors add their Gaussian noise to Act.
//
// Policies with a perception front end can say what it believes about each
// track (TrackEstimates), for pictures; the default says nothing.
//
// Oracle policies (upper bounds for a results table, never deployable) may
// also read the simulator's ground truth through AttachGroundTruth; every
// other policy must ignore it (the default does).
//
// Implementations are not required to be thread-safe.
#ifndef DTD3_COMMON_POLICY_BATCH_POLICY_H_
#define DTD3_COMMON_POLICY_BATCH_POLICY_H_

#include <string>

#include "common/util/check.h"

namespace dtd3::env {
class UavEnv;
struct SensorFrame;
struct TrackEstimate;
}  // namespace dtd3::env

namespace dtd3::policy {

class BatchPolicy {
 public:
  virtual ~BatchPolicy() = default;
  virtual std::string name() const = 0;
  virtual int obs_dim() const = 0;
  virtual int act_dim() const = 0;
  // obs: [n, obs_dim] row-major; actions: [n, act_dim]; row i is copy i.
  virtual void Act(const float* obs, int n, float* actions) = 0;

  // As Act, but row i is environment copy copies[i] (distinct ids >= 0, any
  // subset of the copies, in any order).
  virtual void ActCopies(const float* obs, const int* /*copies*/, int n, float* actions) { Act(obs, n, actions); }

  // True if Sample draws exploratory actions (see above).
  virtual bool samples_exploration() const { return false; }
  // obs [n, obs_dim], standard_normals [n, act_dim] (N(0, 1) draws the
  // caller supplies) -> sampled actions [n, act_dim] in [-1, 1]; row i is
  // copy i. Only for policies whose samples_exploration() is true; calling
  // the default is a bug (DTD3_CHECK).
  virtual void Sample(const float* /*obs*/, int /*n*/, const float* /*standard_normals*/, float* /*actions*/) {
    DTD3_CHECK(false) << "policy " + name() + " does not sample its own exploration";
  }

  // Copy `copy` has just been reset: its next row is the first observation
  // of a new episode.
  virtual void BeginEpisode(int /*copy*/) {}

  // The actions actually executed for rows 0..n-1 of the last Act call
  // ([n, act_dim]), when they differ from this policy's own (a teacher that
  // labels states another policy acts in). Planners that dead-reckon their
  // own commands replace them with these. Default: ignored.
  virtual void ObserveExecutedActions(const float* /*actions*/, int /*n*/) {}

  // frames[i] is the sensor frame row i of the next Act / ActCopies call was
  // built from; valid until that call returns. Default: ignored.
  virtual void ObserveSensorFrames(const env::SensorFrame* const* /*frames*/, int /*n*/) {}

  // Ground truth of the caller's copies: copies[i] is copy i, valid (and
  // reflecting the state the next rows were observed in) until the next
  // call; (nullptr, 0) detaches. Only oracle policies may read it.
  virtual void AttachGroundTruth(const env::UavEnv* /*copies*/, int /*num_copies*/) {}

  // What a perception front end believes about copy `copy`'s tracks after
  // its latest act call (ObservationPipeline::TrackEstimates): up to
  // `capacity` entries, returns how many. Default: none.
  virtual int TrackEstimates(int /*copy*/, env::TrackEstimate* /*out*/, int /*capacity*/) const { return 0; }
};

}  // namespace dtd3::policy

#endif  // DTD3_COMMON_POLICY_BATCH_POLICY_H_
