// ReplayService: the DDS face of one replay table (`dtd3 replay`).
//
//   <ns>/transitions     (actors -> here)   TransitionBatch, validated, inserted
//   <ns>/sample_requests (learner -> here)  SampleRequest, queued in order
//   <ns>/sample_batches  (here -> learner)  SampleBatch, when the rate limiter allows
//   <ns>/priorities      (learner -> here)  PriorityUpdate, applied by key
//   <ns>/status          (here -> monitor)  counters, every status period
//   <snapshot_dir>/replay.snapshot          the table, every
//                        replay.snapshot_every_s and on a clean stop; restored on start
//
// Every incoming batch is stored or rejected with a counted reason
// (layout hash, dimensions, size, non-finite value, sequence number) and a
// rate-limited warning; nothing is dropped silently, nothing crashes.
// Threads: one ingest thread (transitions), one sampling thread (requests
// and priorities), one snapshot thread (periodic snapshots, snapshot.h), and
// the caller's thread for status; all owned, joined by Run before it returns.
// Restart: on start the server restores <snapshot_dir>/replay.snapshot if
// there is one (docs/REPLAY_SNAPSHOT.md); one that cannot be restored
// (corrupt, truncated, another table's) stops it with exit status 2, or,
// with ignore_bad_snapshot, is renamed replay.snapshot.refused and the
// server starts empty.
#ifndef DTD3_REPLAY_SERVER_REPLAY_SERVICE_H_
#define DTD3_REPLAY_SERVER_REPLAY_SERVICE_H_

#include <string>

#include "common/dds/layout.h"
#include "idl/config.pb.h"

namespace dtd3::metrics {
class Registry;
}

namespace dtd3::replay {

struct ReplayServiceOptions {
  // Start empty instead of refusing to start when the snapshot in the
  // snapshot directory cannot be restored (the file is kept aside).
  bool ignore_bad_snapshot = false;
};

// replay.snapshot_dir, or <run.run_dir>/replay_snapshot when that is empty.
std::string SnapshotDir(const config::Config& config);

// Serves until util::StopRequested(). Returns a process exit status: 0, or
// 2 when the snapshot cannot be restored (see above).
// `layout` is the transition layout this run stores (policy::TransitionLayoutFor:
// the table's rows are obs_dim and action_width() values wide).
// `metrics` (may be null): receives every status's numbers (--metrics-port).
int RunReplayService(const config::Config& config, const dds::TransitionLayout& layout,
                     const ReplayServiceOptions& options = {}, metrics::Registry* metrics = nullptr);

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_REPLAY_SERVICE_H_
