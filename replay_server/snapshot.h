// Replay snapshots on disk: one file, <dir>/replay.snapshot, holding a
// table's state (table.h TableState) and the ingest's sequence state
// (sequence_tracker.h), so that a restarted `dtd3 replay` continues where
// the snapshot was. Format, what is saved and what a restart loses:
// docs/REPLAY_SNAPSHOT.md; the header is idl/snapshot.proto.
//
//   Table::Export (in memory, ingest goes on) -> WriteSnapshot -> disk
//   disk -> ReadSnapshot (checked whole) -> Table::Restore
//
// Atomicity: WriteSnapshot writes <dir>/replay.snapshot.tmp, fsyncs it,
// renames it over replay.snapshot and fsyncs the directory, so the file is
// always either the previous snapshot or the new one, whole, even if the
// process or the machine dies mid-write.
// Integrity: every block (the header, each column) carries a CRC-32;
// ReadSnapshot verifies all of them, and every size against the header,
// before it returns anything: a corrupt, truncated or mismatched file is
// refused whole (never half-loaded).
// Threading: free functions, no shared state; call from any thread.
// Costs: O(bytes) each way (~400 MB for a full 1M-item table at 44-dim
// observations), dominated by the disk and CRC-32 (~1 GB/s).
#ifndef DTD3_REPLAY_SERVER_SNAPSHOT_H_
#define DTD3_REPLAY_SERVER_SNAPSHOT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "replay_server/replay_config.h"
#include "replay_server/sequence_tracker.h"
#include "replay_server/status.h"
#include "replay_server/table.h"

namespace dtd3::replay {

inline constexpr char kSnapshotFileName[] = "replay.snapshot";
// Bumped on any change of the file layout (docs/REPLAY_SNAPSHOT.md).
inline constexpr uint32_t kSnapshotFormatVersion = 1;

struct SnapshotContents {
  uint64_t layout_hash = 0;  // dds::TransitionLayout::Hash() of what the table stores
  uint64_t created_unix_ns = 0;
  TableState table;
  std::vector<SequenceTracker::SenderState> senders;
  uint64_t sequence_gaps = 0;
};

// What the restoring server stores; ReadSnapshot refuses any other snapshot.
struct SnapshotExpectation {
  uint64_t layout_hash = 0;
  TransitionShape shape;
  int64_t capacity = 0;
  ReplayConfig::Sampler sampler = ReplayConfig::UNIFORM;
  double alpha = 0.0;  // compared only for PRIORITIZED
};

struct SnapshotWriteStats {
  int64_t bytes = 0;
  double write_ms = 0.0;  // serialise, checksum, write, fsync, rename
};

// Writes `contents` (its first table.size items) to <dir>/replay.snapshot
// atomically, creating `dir` if needed. kInternal naming the path and the
// errno text on any I/O failure (the previous snapshot is then untouched).
Status WriteSnapshot(const std::string& dir, const SnapshotContents& contents, SnapshotWriteStats* stats = nullptr);

// Reads and checks <dir>/replay.snapshot. kNotFound if there is none;
// kDataLoss naming the block for a bad magic, a checksum mismatch, a
// truncated or overlong file; kFailedPrecondition naming the field and both
// values when it is another table's snapshot (format version, layout hash,
// dimensions, capacity, sampler, alpha); kInvalidArgument for impossible
// values. `out` is complete only when the result is ok.
Status ReadSnapshot(const std::string& dir, const SnapshotExpectation& expect, SnapshotContents* out);

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_SNAPSHOT_H_
