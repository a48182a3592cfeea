#include "learner/agent.h"

#include <cstring>
#include <stdexcept>
#include <string>

#include "idl/config.pb.h"
#include "learner/ddpg_agent.h"
#include "learner/dynamic_td3_agent.h"
#include "learner/sac_agent.h"
#include "learner/td3_agent.h"

namespace dtd3::learner {

void MetricList::Add(const char* name, double value) {
  if (size_ == kCapacity) {
    throw std::length_error("MetricList: more than " + std::to_string(kCapacity) + " metrics (adding '" +
                            std::string(name ? name : "(null)") + "')");
  }
  items_[static_cast<size_t>(size_++)] = Metric{name, value};
}

const double* MetricList::Find(const char* name) const {
  for (const Metric& m : *this) {
    if (std::strcmp(m.name, name) == 0) return &m.value;
  }
  return nullptr;
}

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
  throw std::invalid_argument("agent.kind (" + std::to_string(static_cast<int>(config.kind())) +
                              ") is not a known kind; available: TD3, ITD3, TD3_EE, DDPG, SAC, DYNAMIC_TD3");
}

}  // namespace dtd3::learner
