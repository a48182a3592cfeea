// Micro benchmark of the replay core (no transport): insert, sample and
// priority-update throughput of a prioritized table with obs_dim 44,
// act_dim 2, capacity 1e6, insert batches of 128 and sample batches of 64,
// each next to a plain memcpy of the same bytes measured in the same run.
// Prints one JSON object per line:
//   {"bench":"replay_core","metric":"insert_transitions_per_s","value":...,
//    "unit":"transitions/s",...}
// Single-threaded; takes a few seconds and ~1 GB of memory.
//
// RunReplaySnapshotBench: a full 1M-item prioritized table served by an
// inserter thread (batches of 128) and a sampler thread (batches of 64 plus
// their priority updates) while Table::Export copies it and WriteSnapshot
// writes it to a temporary directory. Reports the longest time Export held
// the table lock (the stall; target <= 5 ms), the longest insert and sample
// calls during the snapshot next to the same measured just before it, the
// export and write times, and the file size. ~1.5 GB of memory, ~400 MB of
// disk (removed afterwards), ~10 s.
#ifndef DTD3_REPLAY_SERVER_REPLAY_BENCH_H_
#define DTD3_REPLAY_SERVER_REPLAY_BENCH_H_

#include <ostream>

namespace dtd3::replay {

void RunReplayBench(std::ostream& out);
void RunReplaySnapshotBench(std::ostream& out);

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_REPLAY_BENCH_H_
