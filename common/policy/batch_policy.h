// BatchPolicy: maps a batch of observations to a batch of actions in
// [-1, 1]^act_dim with one call (one batched forward per tick, never one
// call per environment copy). Used by `dtd3 eval` and by actors.
// Implementations are not required to be thread-safe.
#ifndef DTD3_COMMON_POLICY_BATCH_POLICY_H_
#define DTD3_COMMON_POLICY_BATCH_POLICY_H_

#include <string>

namespace dtd3::policy {

class BatchPolicy {
 public:
  virtual ~BatchPolicy() = default;
  virtual std::string name() const = 0;
  virtual int obs_dim() const = 0;
  virtual int act_dim() const = 0;
  // obs: [n, obs_dim] row-major; actions: [n, act_dim].
  virtual void Act(const float* obs, int n, float* actions) = 0;
};

}  // namespace dtd3::policy

#endif  // DTD3_COMMON_POLICY_BATCH_POLICY_H_
