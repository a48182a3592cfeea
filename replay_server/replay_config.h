// Validation of ReplayConfig (idl/config.proto) as a Status, for the replay
// core (Table, snapshots). The rules themselves are written once, in
// config::ValidateReplay (common/config/validate.cc), which `dtd3` runs on
// every configuration; every message names the field path, the value and
// the rule, e.g. "replay.capacity (0) must be in [1, 2^31 - 1]".
#ifndef DTD3_REPLAY_SERVER_REPLAY_CONFIG_H_
#define DTD3_REPLAY_SERVER_REPLAY_CONFIG_H_

#include <string>

#include "idl/config.pb.h"
#include "replay_server/status.h"

namespace dtd3::replay {

using ReplayConfig = ::dtd3::config::ReplayConfig;

// Returns kInvalidArgument naming the first invalid field.
Status ValidateReplayConfig(const ReplayConfig& config, const std::string& prefix = "replay");

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_REPLAY_CONFIG_H_
