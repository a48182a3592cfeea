// CheckpointPolicy: a learner's checkpoint turned into a policy on the
// simulator's raw observations, the one way `dtd3 eval`, the Python module
// and `dtd3 export` read a trained policy, so they act alike.
//
// Load reads the actor (manifest.txt + policy.f32), the agent kind and the
// policy-input record (policy_input.textproto, common/config/policy_input.h).
// AdoptPolicyInput makes a configuration say what the policy was trained
// with: every policy-input setting takes the checkpoint's value, and a
// --set-style override that contradicts it is refused. MakePolicy then
// builds the policy for that configuration: the network alone when the
// policy state is the raw observation, else the perception front end the
// actors ran (PAG-KF, ATREM from the checkpoint's atrem/ or
// perception.atrem_init) in front of it (perception/pipeline_policy.h).
//
// Expected failures are Statuses naming the checkpoint and the cause:
// NOT_FOUND (no checkpoint), DATA_LOSS (a corrupt file), INVALID_ARGUMENT
// (a contradicting override, a configuration the policy does not fit, no
// ATREM model). The network is shared by every policy MakePolicy builds
// (its Forward is const); each built policy has its own front end. Not
// thread-safe.
#ifndef DTD3_LEARNER_CHECKPOINT_POLICY_H_
#define DTD3_LEARNER_CHECKPOINT_POLICY_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/nn/policy.h"
#include "common/policy/batch_policy.h"
#include "common/util/status_or.h"
#include "idl/config.pb.h"

namespace dtd3::learner {

class CheckpointPolicy {
 public:
  // `dir` as the user gave it (it names the checkpoint in messages); a
  // crash-interrupted commit's "<dir>.old" is found as ResolveCheckpointDir does.
  [[nodiscard]] static util::StatusOr<CheckpointPolicy> Load(const std::string& dir);

  // Writes the checkpoint's policy-input settings into `config` and
  // validates it. Returns one line per setting that changed ("perception.pag_kf
  // true, as the checkpoint was trained (the configuration says false)"),
  // or, for a checkpoint from before the record, one warning that the
  // configuration is taken as given. INVALID_ARGUMENT when one of
  // `overrides` sets a policy-input field to another value than the
  // checkpoint's, or the result does not validate; `config` is then unchanged.
  [[nodiscard]] util::StatusOr<std::vector<std::string>> AdoptPolicyInput(const std::vector<std::string>& overrides,
                                                                          config::Config* config) const;

  // The policy on raw observations of `config`'s environment (which should
  // have gone through AdoptPolicyInput), for up to `num_copies` environment
  // copies. INVALID_ARGUMENT when the network's input size is not the
  // configuration's policy state, or ATREM is on with no model to load.
  [[nodiscard]] util::StatusOr<std::unique_ptr<policy::BatchPolicy>> MakePolicy(const config::Config& config,
                                                                                int num_copies) const;

  const std::string& dir() const { return dir_; }  // as given
  const std::string& resolved_dir() const { return resolved_; }
  const std::string& kind() const { return kind_; }  // AgentConfig.Kind name, e.g. "DYNAMIC_TD3"
  int64_t updates() const { return updates_; }
  const nn::PolicyNetwork& network() const { return *network_; }
  // The policy-input record, absent for a checkpoint from before it.
  const std::optional<config::Config>& policy_input() const { return policy_input_; }

 private:
  std::string dir_;
  std::string resolved_;
  std::string kind_;
  int64_t updates_ = 0;
  std::shared_ptr<nn::PolicyNetwork> network_;
  std::optional<config::Config> policy_input_;
};

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_CHECKPOINT_POLICY_H_
