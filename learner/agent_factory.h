// The agent factory: the one place that maps agent.kind to a concrete
// agent, so the Agent interface (agent.h) knows no implementation.
#ifndef DTD3_LEARNER_AGENT_FACTORY_H_
#define DTD3_LEARNER_AGENT_FACTORY_H_

#include <memory>

#include "idl/config.pb.h"
#include "learner/agent.h"

namespace dtd3::learner {

// Builds the agent for config.kind(): TD3 and ITD3 (TD3 trained from
// prioritized replay; the replay side differs, the agent is the same), and
// DYNAMIC_TD3 (the constrained agent; with safe_decision off, plain TD3),
// and SAC (whose actors sample from a tanh-Gaussian: PolicyLayoutHash is
// that of the Gaussian-head nn::PolicyNetwork).
// Throws std::invalid_argument naming the kind for kinds not implemented yet
// and for invalid dimensions or hyperparameters.
std::unique_ptr<Agent> MakeAgent(const config::AgentConfig& config, int obs_dim, int act_dim);

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_AGENT_FACTORY_H_
