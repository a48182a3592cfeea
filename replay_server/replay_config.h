// Validation of ReplayConfig (idl/config.proto): the one function that says
// which replay settings are legal. Every message names the field path, the
// value and the rule, e.g. "replay.capacity (0) must be >= 1".
//
// TODO(lead): common/config's Validate() should call this for `replay`.
#ifndef DTD3_REPLAY_SERVER_REPLAY_CONFIG_H_
#define DTD3_REPLAY_SERVER_REPLAY_CONFIG_H_

#include <string>

#include "idl/config.pb.h"
#include "replay_server/status.h"

namespace dtd3::replay {

using ReplayConfig = ::dtd3::config::ReplayConfig;

// Returns kInvalidArgument naming the first invalid field. Rules:
// capacity in [1, 2^31 - 1]; alpha finite >= 0; beta_start, beta_end in
// [0, 1]; beta_anneal_samples >= 0; priority_eps finite >= 0;
// min_size_to_sample in [1, capacity]; samples_per_insert finite >= 0;
// samples_per_insert_error_buffer finite >= 0, and when samples_per_insert
// > 0 at least (samples_per_insert + 1) / 2 so that one insert or one sample
// can always proceed (otherwise the limiter can deadlock); snapshot_every_s
// finite >= 0.
Status ValidateReplayConfig(const ReplayConfig& config, const std::string& prefix = "replay");

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_REPLAY_CONFIG_H_
