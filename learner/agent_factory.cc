#include "learner/agent_factory.h"

#include "common/util/check.h"
#include "learner/ddpg_agent.h"
#include "learner/dynamic_td3_agent.h"
#include "learner/sac_agent.h"
#include "learner/td3_agent.h"

namespace dtd3::learner {

std::unique_ptr<Agent> MakeAgent(const config::AgentConfig& config, int obs_dim, int act_dim) {
  switch (config.kind()) {
    case config::AgentConfig::TD3:
    case config::AgentConfig::ITD3:    // prioritized replay lives in the replay server
    case config::AgentConfig::TD3_EE:  // TD3 + the entropy bonus in its targets
      return std::make_unique<Td3Agent>(config, obs_dim, act_dim);
    case config::AgentConfig::DDPG:
      return std::make_unique<DdpgAgent>(config, obs_dim, act_dim);
    case config::AgentConfig::DYNAMIC_TD3:
      // safe_decision off: the ablation rows without the constrained layer.
      if (!config.safe_decision()) return std::make_unique<Td3Agent>(config, obs_dim, act_dim);
      return std::make_unique<DynamicTd3Agent>(config, obs_dim, act_dim);
    case config::AgentConfig::SAC:
      return std::make_unique<SacAgent>(config, obs_dim, act_dim);
  }
  // config::Validate refuses a kind outside the enum; here one is a bug.
  DTD3_CHECK(false) << "agent.kind (" << static_cast<int>(config.kind())
                    << ") is not a known kind; available: TD3, ITD3, TD3_EE, DDPG, SAC, DYNAMIC_TD3";
  return nullptr;
}

}  // namespace dtd3::learner
