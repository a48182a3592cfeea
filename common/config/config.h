// Loading and validating the run configuration (idl/config.proto).
//
// A configuration is a protobuf text file plus `--set path=value` overrides,
// applied in order, then validated as a whole. Any problem is reported as a
// ConfigError whose message names the field path, the value and the rule,
// e.g. "env.dt_s (-1) must be > 0". Callers in the CLI turn it into exit
// status 2.
#ifndef DTD3_COMMON_CONFIG_CONFIG_H_
#define DTD3_COMMON_CONFIG_CONFIG_H_

#include <stdexcept>
#include <string>
#include <vector>

#include "idl/config.pb.h"

namespace dtd3::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses `path` (protobuf text format). Empty path = all defaults.
// Throws ConfigError on unreadable files, syntax errors, unknown fields.
Config ParseConfigFile(const std::string& path);
// The same for text already in memory; `source` names it in errors
// ("<source>: line 3:7: ...").
Config ParseConfigText(const std::string& text, const std::string& source);

// Applies one "a.b.c=value" override. Repeated fields take a comma-separated
// list. Throws ConfigError for unknown paths or values of the wrong type.
void ApplyOverride(const std::string& assignment, Config* config);

// Settings whose default depends on others, filled in where unset:
// replay.sampler is PRIORITIZED for agent.kind ITD3 and DYNAMIC_TD3 (the
// SumTree PER is part of those methods), UNIFORM otherwise; agent.network
// is SET_ENCODER for env.observation EGOCENTRIC (the default), MLP for the
// other layouts, which the encoder cannot read.
void ResolveDefaults(Config* config);

// The most sample requests a learner keeps in flight
// (learner.requests_in_flight); the replay server's history of answers is at
// least this deep (common/dds/topics.h, kSampleBatches).
inline constexpr int kMaxRequestsInFlight = 64;

// ParseConfigFile + every override + ResolveDefaults + Validate.
Config LoadConfig(const std::string& path, const std::vector<std::string>& overrides);

// Throws ConfigError naming the first invalid field ("env.dt_s (0) must be > 0").
void Validate(const Config& config);
void ValidateEnv(const EnvConfig& env, const std::string& prefix = "env");
// Also called by learner::LagrangeMultiplier, so the rules have one home.
void ValidateLagrange(const LagrangeConfig& lagrange, const std::string& prefix = "agent.lagrange");
void ValidateReplay(const ReplayConfig& replay, const std::string& prefix = "replay");

// The resolved configuration as text format (written into run directories).
std::string ToText(const Config& config);

}  // namespace dtd3::config

#endif  // DTD3_COMMON_CONFIG_CONFIG_H_
