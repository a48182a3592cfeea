// The actor network's head for an agent kind (and its network, below):
// SAC's actors sample from a
// tanh-Gaussian (nn::PolicyHead::kGaussian); every other kind runs the
// deterministic tanh actor plus the actor's exploration noise. The actor
// service builds its nn::PolicyNetwork with this head, and the learner's
// agent reports the matching PolicyLayoutHash, so weights from a learner of
// another kind are rejected by the hash. Header-only, torch-free.
#ifndef DTD3_COMMON_POLICY_POLICY_HEAD_H_
#define DTD3_COMMON_POLICY_POLICY_HEAD_H_

#include "common/nn/policy.h"
#include "idl/config.pb.h"

namespace dtd3::policy {

inline nn::PolicyHead PolicyHeadFor(const config::AgentConfig& agent) {
  return agent.kind() == config::AgentConfig::SAC ? nn::PolicyHead::kGaussian : nn::PolicyHead::kDeterministic;
}

// The network of agent.network, for the actor's PolicyNetwork and the
// learner's actors and critics alike (the kind is part of the layout hash).
inline nn::NetworkKind NetworkKindFor(const config::AgentConfig& agent) {
  return agent.network() == config::AgentConfig::SET_ENCODER ? nn::NetworkKind::kSetEncoder : nn::NetworkKind::kMlp;
}

}  // namespace dtd3::policy

#endif  // DTD3_COMMON_POLICY_POLICY_HEAD_H_
