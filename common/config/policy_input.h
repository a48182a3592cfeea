// What a trained policy's input means: the settings that turn the
// simulator's observation into the policy state (env.observation, the
// perception switches, the filter, fusion and predictor settings). Two
// configurations that differ here feed a policy different numbers, even
// when the state has the same size (PAG-KF on and ATREM off against the
// reverse). The learner records them in every checkpoint
// (policy_input.textproto); `dtd3 eval` takes them from there
// (docs/TRAINING.md, "Self-describing checkpoints").
#ifndef DTD3_COMMON_CONFIG_POLICY_INPUT_H_
#define DTD3_COMMON_CONFIG_POLICY_INPUT_H_

#include <optional>
#include <string>
#include <vector>

#include "common/util/status.h"
#include "common/util/status_or.h"
#include "idl/config.pb.h"

namespace dtd3::config {

// The file in a checkpoint directory.
inline constexpr char kPolicyInputFile[] = "policy_input.textproto";

// `config` reduced to its policy-input settings, every field of them
// written out (defaults included), so the record does not depend on the
// defaults of the build that reads it. Training-only settings
// (perception.atrem_init, perception.online) are left out.
Config PolicyInputOf(const Config& config);

// One setting whose value differs: its field path and both values as text.
struct InputDifference {
  std::string field;  // e.g. "perception.pag_kf"
  std::string saved;
  std::string given;
};

// The policy-input settings of `given` that differ from `saved`, in field
// order (both are reduced with PolicyInputOf first).
std::vector<InputDifference> DiffPolicyInput(const Config& saved, const Config& given);

// Replaces `config`'s policy-input settings with `saved`'s.
void AdoptPolicyInput(const Config& saved, Config* config);

// Writes PolicyInputOf(config) to DIR/policy_input.textproto (through a
// temporary file and a rename). INTERNAL if it cannot (the previous record
// stays).
[[nodiscard]] util::Status WritePolicyInput(const std::string& dir, const Config& config);

// The record in DIR/policy_input.textproto; nullopt when there is none (a
// checkpoint from before the record), DATA_LOSS naming the file when it
// cannot be parsed.
[[nodiscard]] util::StatusOr<std::optional<Config>> ReadPolicyInput(const std::string& dir);

// What `dtd3 eval` does with a checkpoint's record: every policy-input
// setting of `config` that differs from `saved` takes `saved`'s value, and
// the differences are returned (for the log), unless one of `overrides`
// (the user's "path=value" --set lines) sets it: then ConfigError naming
// the field and both values, and `config` is unchanged.
std::vector<InputDifference> ResolvePolicyInput(const Config& saved, const std::vector<std::string>& overrides,
                                                Config* config);

// True if the override "path=value" sets `field` or a message containing
// it ("perception.filter=..." sets "perception.filter.window").
bool OverrideSets(const std::string& override_text, const std::string& field);

}  // namespace dtd3::config

#endif  // DTD3_COMMON_CONFIG_POLICY_INPUT_H_
