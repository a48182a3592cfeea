// The replay server's configuration (ReplayConfig, idl/config.proto) read
// once, for the replay core: its validation as a Status, and the parts of a
// table it describes (the Table itself knows no schema). The validation
// rules are written once, in config::ValidateReplay
// (common/config/validate.cc), which `dtd3` runs on every configuration;
// every message names the field path, the value and the rule, e.g.
// "replay.capacity (0) must be in [1, 2^31 - 1]".
#ifndef DTD3_REPLAY_SERVER_REPLAY_CONFIG_H_
#define DTD3_REPLAY_SERVER_REPLAY_CONFIG_H_

#include <string>

#include "idl/config.pb.h"
#include "replay_server/rate_limiter.h"
#include "replay_server/status.h"
#include "replay_server/table.h"

namespace dtd3::replay {

using ReplayConfig = ::dtd3::config::ReplayConfig;

// Returns kInvalidArgument naming the first invalid field.
Status ValidateReplayConfig(const ReplayConfig& config, const std::string& prefix = "replay");

// The rate limiter of samples_per_insert, min_size_to_sample and
// samples_per_insert_error_buffer (rate_limiter.h: min/max_diff =
// spi * min_size -+ error buffer; spi 0 means no ratio).
RateLimiter::Params RateLimiterParamsFrom(const ReplayConfig& config);

// What a table of `config` is made of: capacity, the selector (uniform, or
// prioritized with alpha), the rate limiter above, and the importance
// sampling settings. CHECKs that `config` is valid (config::Validate has
// refused a bad one before any table is built).
TableParts TablePartsFrom(const ReplayConfig& config);

// The other way, for logs and the snapshot file: the replay.sampler of a
// table whose selector is (or is not) prioritized.
inline ReplayConfig::Sampler SamplerOf(bool prioritized) {
  return prioritized ? ReplayConfig::PRIORITIZED : ReplayConfig::UNIFORM;
}

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_REPLAY_CONFIG_H_
