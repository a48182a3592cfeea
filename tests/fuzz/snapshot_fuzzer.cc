// fuzz_snapshot: a replay snapshot file (replay_server/snapshot.h,
// docs/REPLAY_SNAPSHOT.md) through what `dtd3 replay` does at start
// (replay_service.cc RestoreSnapshot): ReadSnapshot against the expectation
// of a 64-item prioritized table of 4-dim observations, then
// Table::Restore and SequenceTracker::Restore, then a sample.
// Contracts: ReadSnapshot refuses a corrupt, truncated or mismatched file
// with a status (never half-loads, never crashes); whatever it accepts
// restores into the table (a CHECK in SequenceTracker::Restore would fire
// for a sender listed twice) and samples finite values.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "replay_server/sequence_tracker.h"
#include "replay_server/snapshot.h"
#include "replay_server/table.h"
#include "tests/fuzz/fuzz_common.h"

using namespace dtd3;

namespace {

// One scratch directory per process, removed when the process exits.
struct Scratch {
  Scratch()
      : dir((std::filesystem::temp_directory_path() / ("dtd3_fuzz_snapshot_" + std::to_string(getpid()))).string()) {
    std::filesystem::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  const std::string dir;
};

const std::string& ScratchDir() {
  static const Scratch scratch;
  return scratch.dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& dir = ScratchDir();
  {
    std::ofstream out(dir + "/" + replay::kSnapshotFileName, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  const config::ReplayConfig rc = fuzz::FuzzReplayConfig(config::ReplayConfig::PRIORITIZED);
  const replay::SnapshotExpectation expect{fuzz::FuzzLayout().Hash(), replay::TransitionShape{4, 2},
                                           fuzz::kFuzzCapacity, rc.sampler(), rc.alpha()};
  replay::SnapshotContents c;
  const replay::Status st = replay::ReadSnapshot(dir, expect, &c);
  if (!st.ok()) {
    DTD3_FUZZ_ASSERT(!st.message().empty());
    return 0;
  }
  replay::Table table(replay::TablePartsFrom(rc), replay::TransitionShape{4, 2});
  const replay::Status rs = table.Restore(c.table);
  if (!rs.ok()) return 0;  // inconsistent state: refused, table untouched
  replay::SequenceTracker sequences;
  sequences.Restore(c.senders, c.sequence_gaps);
  DTD3_FUZZ_ASSERT(sequences.senders() == c.senders.size());
  if (table.Stats().size == 0) return 0;
  replay::SampleBuffers buffers(8, table.shape());
  DTD3_FUZZ_ASSERT(table.SampleBatch(8, std::chrono::nanoseconds(0), buffers.Output()).ok());
  for (float v : buffers.transitions.obs) DTD3_FUZZ_ASSERT(std::isfinite(v));
  for (float w : buffers.weights) DTD3_FUZZ_ASSERT(std::isfinite(w) && w >= 0.0f && w <= 1.0f);
  return 0;
}
