#include "replay_server/replay_config.h"

#include "common/config/config.h"

namespace dtd3::replay {

Status ValidateReplayConfig(const ReplayConfig& c, const std::string& prefix) {
  try {
    config::ValidateReplay(c, prefix);
  } catch (const config::ConfigError& e) {
    return Status::InvalidArgument(e.what());
  }
  return Status::Ok();
}

}  // namespace dtd3::replay
