// ApfPlanner: a classical, non-learning artificial-potential-field planner.
// Attraction to the goal plus repulsion from every obstacle the observation
// shows (the 3 static and 5 dynamic relative positions; sentinel slots are
// ignored), turned into unicycle controls by a heading/speed controller.
// It reads only the 29-value observation, exactly what the learned
// baselines see, so its row in a results table is comparable.
// Stateless apart from configuration; Act costs O(n) and never allocates.
#ifndef DTD3_COMMON_PLANNERS_APF_PLANNER_H_
#define DTD3_COMMON_PLANNERS_APF_PLANNER_H_

#include "common/policy/batch_policy.h"
#include "idl/config.pb.h"

namespace dtd3::planners {

struct ApfParams {
  double attraction = 1.0;            // weight of the unit goal direction
  double static_influence_m = 14.0;   // repulsion range from a static centre
  double dynamic_influence_m = 12.0;  // repulsion range from a threat centre
  double repulsion = 30.0;            // weight of the repulsive term
  double heading_gain = 2.0;          // w = gain * heading error (rad/s)
  double cruise_fraction = 0.8;       // target speed as a fraction of v_max
};

class ApfPlanner : public policy::BatchPolicy {
 public:
  explicit ApfPlanner(const config::EnvConfig& env, ApfParams params = {});
  std::string name() const override { return "apf"; }
  int obs_dim() const override;
  int act_dim() const override;
  void Act(const float* obs, int n, float* actions) override;

 private:
  void ActOne(const float* obs, float* action) const;
  config::EnvConfig env_;
  ApfParams params_;
  int obs_dim_;  // env::ObservationDim(env)
};

}  // namespace dtd3::planners

#endif  // DTD3_COMMON_PLANNERS_APF_PLANNER_H_
