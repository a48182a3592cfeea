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
// and priorities), one snapshot thread (periodic snapshots, replay_snapshots.h), and
// the caller's thread for status; all owned, joined by Run before it returns.
// The service is a class (ReplayService, below) so that tests and other
// programs can build it from their own parts and run it in-process
// (replay_service_test.cc); `dtd3 replay` is RunReplayService.
// Restart: on start the server restores <snapshot_dir>/replay.snapshot if
// there is one (docs/REPLAY_SNAPSHOT.md); one that cannot be restored
// (corrupt, truncated, another table's) stops it with exit status 2, or,
// with ignore_bad_snapshot, is renamed replay.snapshot.refused and the
// server starts empty.
#ifndef DTD3_REPLAY_SERVER_REPLAY_SERVICE_H_
#define DTD3_REPLAY_SERVER_REPLAY_SERVICE_H_

#include <cstdint>
#include <memory>
#include <string>

#include "common/dds/layout.h"
#include "common/util/stop_token.h"
#include "idl/config.pb.h"

namespace dtd3::metrics {
class Registry;
}
namespace dtd3::dds {
class DdsContext;
}

namespace dtd3::replay {

class Table;

struct ReplayServiceOptions {
  // Start empty instead of refusing to start when the snapshot in the
  // snapshot directory cannot be restored (the file is kept aside).
  bool ignore_bad_snapshot = false;
};

// What the service has done so far (the numbers of its status report).
struct ReplayCounters {
  int64_t size = 0;
  int64_t inserts = 0;  // transitions stored
  int64_t samples = 0;  // transitions sampled
  int64_t priority_updates = 0;
  int64_t stale_priority_updates = 0;
  // Transition batches refused, by reason (rejected_by_reason).
  uint64_t rejected_layout_hash = 0;
  uint64_t rejected_dimensions = 0;
  uint64_t rejected_size = 0;
  uint64_t rejected_invalid_value = 0;
  uint64_t rejected_sequence = 0;
  uint64_t gap_batches = 0;          // batches a sender skipped
  uint64_t duplicate_batches = 0;    // at or below a sender's last stored seq_no: dropped
  uint64_t conflicting_batches = 0;  // from a writer other than the one owning the claimed identity
  uint64_t bad_priority_updates = 0;
  uint64_t bad_requests = 0;    // sample requests of another layout
  // Refused: from a writer other than the learner's (dds::SourcePin).
  uint64_t foreign_requests = 0;
  uint64_t foreign_priority_updates = 0;
  uint64_t unsent_batches = 0;  // sample batches that could not be written
  uint64_t senders = 0;         // live senders (what the insert credits divide among)
};

// One replay server, built from its parts:
//   `table`   its core (MakeReplayTable builds the configured one);
//   `dds`     the participant its topics open on (not owned; outlives it);
//   `stop`    ends Run, as does the process-wide stop (SIGINT/SIGTERM).
// `config` gives the run's settings (status period, snapshots); `layout`
// the transition layout this run stores (policy::TransitionLayoutFor: the
// table's rows are obs_dim and action_width() values wide). `metrics` (may
// be null) receives every status's numbers (--metrics-port).
class ReplayService {
 public:
  ReplayService(const config::Config& config, const dds::TransitionLayout& layout, std::unique_ptr<Table> table,
                dds::DdsContext* dds, util::StopToken stop, const ReplayServiceOptions& options = {},
                metrics::Registry* metrics = nullptr);
  ~ReplayService();
  ReplayService(const ReplayService&) = delete;
  ReplayService& operator=(const ReplayService&) = delete;

  // Serves until stopped. Returns a process exit status: 0, or 2 when the
  // snapshot cannot be restored (see above). Call once.
  int Run();
  // Safe from any thread, while Run runs or after.
  ReplayCounters Counters() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

// replay.snapshot_dir, or <run.run_dir>/replay_snapshot when that is empty.
std::string SnapshotDir(const config::Config& config);

// The table `config.replay()` describes, for rows of `layout`.
std::unique_ptr<Table> MakeReplayTable(const config::Config& config, const dds::TransitionLayout& layout);

// `dtd3 replay`: the service on its own participant, until
// util::StopRequested().
int RunReplayService(const config::Config& config, const dds::TransitionLayout& layout,
                     const ReplayServiceOptions& options = {}, metrics::Registry* metrics = nullptr);

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_REPLAY_SERVICE_H_
