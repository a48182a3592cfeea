// ScenarioSampler: which scenario of actor.mixture an actor's next episode
// plays (training on a mixture of scenarios; docs/TRAINING.md, "Mixture").
//
// FIXED_WEIGHTS: P(i) = w_i / sum w. FAILURE_RATE: P(i) proportional to
// w_i (floor + f_i), f_i an EMA (decay kFailureDecay, starting at 1) of
// "episode i failed" over this actor's episodes of scenario i, so training
// goes where the policy fails and no scenario is ever dropped.
// Transport-free, deterministic from its seed, no allocation after
// construction. Not thread-safe (the rollout worker's thread owns it).
#ifndef DTD3_ACTOR_SCENARIO_SAMPLER_H_
#define DTD3_ACTOR_SCENARIO_SAMPLER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "common/env/rng.h"
#include "idl/config.pb.h"

namespace dtd3::actor {

class ScenarioSampler {
 public:
  static constexpr double kFailureDecay = 0.98;

  // A negative count, a non-finite or negative weight, or weights that sum
  // to 0 are DTD3_CHECKs naming the field (config::Validate refuses them
  // first). An empty
  // actor.mixture gives an empty sampler (Draw must not be called).
  ScenarioSampler(const config::ActorConfig& actor, uint64_t seed);

  bool empty() const { return scenarios_.empty(); }
  int size() const { return static_cast<int>(scenarios_.size()); }
  const config::MixtureScenario& scenario(int i) const { return scenarios_[i]; }

  // An index in [0, size()), drawn with the current probabilities.
  int Draw();
  // The outcome of an episode of scenario i (moves f_i under FAILURE_RATE).
  void Record(int i, bool success);
  // The current P(i).
  double probability(int i) const;
  int64_t episodes(int i) const { return episodes_[i]; }
  int64_t successes(int i) const { return successes_[i]; }
  double failure_rate(int i) const { return failure_[i]; }
  // "s1d1 p 0.12 success 0.95 (40 episodes), ..." for a status line.
  std::string Summary() const;

 private:
  double Weight(int i) const;

  std::vector<config::MixtureScenario> scenarios_;
  bool by_failure_;
  double floor_;
  std::vector<double> failure_;
  std::vector<int64_t> episodes_, successes_;
  env::Rng rng_;
};

}  // namespace dtd3::actor

#endif  // DTD3_ACTOR_SCENARIO_SAMPLER_H_
