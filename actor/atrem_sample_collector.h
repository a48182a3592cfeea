// AtremSampleCollector: the actor's half of online ATREM training
// (docs/PERCEPTION.md, "Online training"). Transport-free; the actor
// service sends what it collects as wire::AtremSamples.
//
// Data path, after every tick of the K environment copies:
//   copy i's current sensor frame and its threats' true state
//   -> AtremLabeler i (its own PAG-KF per track id, the pipeline's filter
//      settings; a hindsight delay line of h steps) -> labelled samples
//   -> each kept with probability perception.online.sample_fraction
//   -> appended to the outgoing columns (input row, target, constant-
//      velocity baseline).
// A copy whose episode ended this tick restarts its labeler on the first
// frame of the next episode; samples of the ended episode's last h steps
// have no label (the true future is not simulated) and are not sent.
// Storage is preallocated for `capacity` samples; when the caller does not
// Take them in time, the oldest are overwritten and counted as dropped
// (nothing is lost silently). No allocation per tick after the first
// ticks (the labelers' delay lines keep their capacity).
// Not thread-safe.
#ifndef DTD3_ACTOR_ATREM_SAMPLE_COLLECTOR_H_
#define DTD3_ACTOR_ATREM_SAMPLE_COLLECTOR_H_

#include <cstdint>
#include <vector>

#include "common/env/rng.h"
#include "common/env/vec_env.h"
#include "common/perception/atrem_data.h"
#include "idl/config.pb.h"

namespace dtd3::actor {

class AtremSampleCollector {
 public:
  // `config` must have passed config::Validate; `capacity` >= 1 samples.
  AtremSampleCollector(const config::Config& config, int num_envs, uint64_t seed, int capacity);

  // After a tick (and once after the copies' first reset): results[i] of
  // that tick, or null for the first call (every copy starts an episode).
  void Observe(const env::VecEnv& envs, const env::StepResult* results);

  int input_floats() const { return input_floats_; }
  int pending() const { return count_; }
  // Moves up to `max_count` pending samples, oldest first, into the three
  // column vectors (resized: [n, input_floats], [n, 2], [n, 2]); returns n.
  int Take(int max_count, std::vector<float>* inputs, std::vector<float>* targets_m, std::vector<float>* baseline_m);

  int64_t labelled() const { return labelled_; }  // every label made
  int64_t kept() const { return kept_; }          // labels kept by the subsample
  int64_t dropped() const { return dropped_; }    // kept, then overwritten before Take

 private:
  void Keep(const perception::AtremDataset& from, int i);

  const int input_floats_;
  const double fraction_;
  std::vector<perception::AtremLabeler> labelers_;
  perception::AtremDataset scratch_;  // one copy's new labels of this tick
  // Ring of `capacity_` samples: [capacity, input_floats], [capacity, 2] x 2.
  const int capacity_;
  std::vector<float> inputs_, targets_, baselines_;
  int head_ = 0, count_ = 0;
  env::Rng rng_;  // the subsample's draws
  int64_t labelled_ = 0, kept_ = 0, dropped_ = 0;
};

}  // namespace dtd3::actor

#endif  // DTD3_ACTOR_ATREM_SAMPLE_COLLECTOR_H_
