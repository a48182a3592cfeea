#include "learner/agent.h"

#include <stdexcept>

#include "idl/config.pb.h"
#include "learner/td3_agent.h"

namespace dtd3::learner {

std::unique_ptr<Agent> MakeAgent(const config::AgentConfig& config, int obs_dim, int act_dim) {
  switch (config.kind()) {
    case config::AgentConfig::TD3:
    case config::AgentConfig::ITD3:  // prioritized replay lives in the replay server
      return std::make_unique<Td3Agent>(config, obs_dim, act_dim);
    case config::AgentConfig::DDPG:
    case config::AgentConfig::SAC:
    case config::AgentConfig::TD3_EE:
    case config::AgentConfig::DYNAMIC_TD3:
      break;
  }
  throw std::invalid_argument("agent.kind (" + config::AgentConfig::Kind_Name(config.kind()) +
                              ") is not implemented yet; available: TD3, ITD3");
}

}  // namespace dtd3::learner
