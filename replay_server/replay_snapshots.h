// The replay server's snapshots of its table (snapshot.h writes them): the
// restore at start, the periodic ones every replay.snapshot_every_s on a
// thread of their own, the final one on a clean stop, and what they did so
// far for the status report. Transport-free: the ReplayService
// (replay_service.h) owns one and drives it; the directory is
// SnapshotDir(config) (replay_service.h).
// Threading: RestoreAtStart before ingest starts; Start, Join and TakeFinal
// from the thread that runs the service; AppendStatusJson from any thread
// once RestoreAtStart returned (the counters are under a mutex).
// Errors: a snapshot that cannot be restored makes RestoreAtStart return
// false (the server must not start) unless ignore_bad_snapshot; a snapshot
// that cannot be written is logged and counted, the previous one stays.
#ifndef DTD3_REPLAY_SERVER_REPLAY_SNAPSHOTS_H_
#define DTD3_REPLAY_SERVER_REPLAY_SNAPSHOTS_H_

#include <cstdint>
#include <string>
#include <thread>

#include "common/dds/layout.h"
#include "common/util/mutex.h"
#include "common/util/stop_token.h"
#include "common/util/thread_annotations.h"
#include "idl/config.pb.h"

namespace dtd3::replay {

class SequenceTracker;
class Table;

class ReplaySnapshots {
 public:
  // `table` and `sequences` are the service's (not owned; they outlive
  // this): the sequence tracker is written under the table's lock, and a
  // snapshot reads it there too. `stop` ends the periodic snapshots.
  ReplaySnapshots(const config::Config& config, const dds::TransitionLayout& layout, Table* table,
                  SequenceTracker* sequences, util::StopToken stop);
  ~ReplaySnapshots();  // joins the periodic snapshots' thread, if running
  ReplaySnapshots(const ReplaySnapshots&) = delete;
  ReplaySnapshots& operator=(const ReplaySnapshots&) = delete;

  // Loads the snapshot, if any, into the table and the sequence tracker.
  // False: it cannot be restored and the server must not start
  // (`ignore_bad_snapshot` not set; with it, the file is set aside).
  [[nodiscard]] bool RestoreAtStart(bool ignore_bad_snapshot);
  // Starts the periodic snapshots (none when replay.snapshot_every_s <= 0).
  void Start();
  // Waits for the periodic snapshots to end: within 100 ms of the stop, or
  // after the snapshot under way.
  void Join();
  // The snapshot of a clean stop, once nothing changes the table any more.
  void TakeFinal() { TakeSnapshot("stop"); }

  // Appends the status report's snapshot fields, "restored_items" to
  // "last_snapshot_unix_ns", comma-separated, without braces.
  void AppendStatusJson(std::string* json) const;

 private:
  // What the snapshots did so far, for the status report.
  struct Counters {
    uint64_t written = 0;
    uint64_t failed = 0;
    int64_t last_items = 0;
    double last_ms = 0.0;
    double last_stall_ms = 0.0;
    double max_stall_ms = 0.0;
    uint64_t last_unix_ns = 0;
  };

  // Periodic snapshots; the final one is TakeFinal's, after ingest stopped.
  void Loop();
  void TakeSnapshot(const char* why);

  const std::string dir_;
  const uint64_t layout_hash_;
  const double every_s_;  // replay.snapshot_every_s
  Table* const table_;
  SequenceTracker* const sequences_;
  const util::StopToken stop_;
  int64_t restored_items_ = 0;  // set before the threads start
  std::thread thread_;
  mutable util::Mutex mu_;
  Counters counters_ GUARDED_BY(mu_);
};

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_REPLAY_SNAPSHOTS_H_
