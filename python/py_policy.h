// dtd3.Policy: a trained checkpoint (dtd3.load_policy) or one of the
// planners (dtd3.planner), callable on a batch of observations.
//
// policy(obs) -> actions [n, 2] in [-1, 1], for a checkpoint whose policy
// state is the raw observation (the defaults: no perception front end),
// rows independent. policy(obs, env) binds the policy to that VectorEnv:
// row i is copy i, a copy's new episode (reset or autoreset) restarts its
// state, and a front end (PAG-KF, ATREM) follows each copy's sensor frames
// as the actors' front end does. Planners and front-end policies need the
// env (they keep per-copy state); calling them without raises ValueError.
// Binding to another env rebuilds the per-copy state. The network's
// Forward is the one `dtd3 eval` runs (LibTorch, one thread), so actions
// are those of the C++ evaluator.
//
// evaluate() builds a fresh BatchPolicy of the same source (Build) for the
// evaluator, so a bound policy's state is not disturbed.
#ifndef DTD3_PYTHON_PY_POLICY_H_
#define DTD3_PYTHON_PY_POLICY_H_

#include <memory>
#include <string>
#include <vector>

#include "common/policy/batch_policy.h"
#include "learner/checkpoint_policy.h"
#include "python/py_vector_env.h"

namespace dtd3::python {

class PyPolicy {
 public:
  // Raise ValueError (FileNotFoundError for a missing checkpoint) with the
  // checkpoint's message. `overrides` (path=value) set policy-input fields;
  // one that contradicts the checkpoint's record raises.
  static std::shared_ptr<PyPolicy> FromCheckpoint(const std::string& dir, const std::vector<std::string>& overrides);
  // apf, mpc, mpc-oracle (the oracle reads the env's ground truth: an upper
  // bound, not deployable). Settings come from the env's configuration.
  static std::shared_ptr<PyPolicy> Planner(const std::string& name);

  FloatArray Call(const FloatArray& obs, PyVectorEnv* env);

  // A fresh policy for `config` (for a checkpoint: its policy input adopted
  // into `config` first, with `overrides` checked against it) and up to
  // `copies` copies. Raises ValueError.
  std::unique_ptr<policy::BatchPolicy> Build(config::Config* config, const std::vector<std::string>& overrides,
                                             int copies) const;

  std::string name() const;
  bool needs_env() const { return needs_env_; }
  const learner::CheckpointPolicy* checkpoint() const { return checkpoint_.get(); }
  // The checkpoint's policy state size (the raw observation's when raw); 0 for planners.
  int state_dim() const;

 private:
  std::string planner_;
  std::shared_ptr<const learner::CheckpointPolicy> checkpoint_;
  std::vector<std::string> overrides_;
  bool needs_env_ = true;
  std::unique_ptr<policy::BatchPolicy> free_;  // raw checkpoint, called without an env

  uint64_t bound_serial_ = 0;
  std::unique_ptr<policy::BatchPolicy> bound_;
  std::vector<uint64_t> seen_episode_;
  std::vector<const env::SensorFrame*> frames_;
  std::vector<int> copies_;
};

}  // namespace dtd3::python

#endif  // DTD3_PYTHON_PY_POLICY_H_
