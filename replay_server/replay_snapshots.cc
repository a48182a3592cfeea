#include "replay_server/replay_snapshots.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>
#include <thread>
#include <utility>

#include "common/config/config.h"
#include "common/util/clock.h"
#include "common/util/logging.h"
#include "replay_server/replay_service.h"
#include "replay_server/sequence_tracker.h"
#include "replay_server/snapshot.h"
#include "replay_server/table.h"

namespace dtd3::replay {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

}  // namespace

ReplaySnapshots::ReplaySnapshots(const config::Config& config, const dds::TransitionLayout& layout, Table* table,
                                 SequenceTracker* sequences, util::StopToken stop)
    : dir_(SnapshotDir(config)),
      layout_hash_(layout.Hash()),
      every_s_(config.replay().snapshot_every_s()),
      table_(table),
      sequences_(sequences),
      stop_(std::move(stop)) {}

ReplaySnapshots::~ReplaySnapshots() { Join(); }

bool ReplaySnapshots::RestoreAtStart(bool ignore_bad_snapshot) {
  const SnapshotExpectation expect{layout_hash_, table_->shape(), table_->capacity(), SamplerOf(table_->prioritized()),
                                   table_->alpha()};
  const auto t0 = Clock::now();
  SnapshotContents c;
  Status st = ReadSnapshot(dir_, expect, &c);
  if (st.code() == StatusCode::kNotFound) {
    spdlog::info("replay: no snapshot in {}; starting empty", dir_);
    return true;
  }
  if (st.ok()) st = table_->Restore(c.table);
  if (st.ok()) {
    sequences_->Restore(c.senders, c.sequence_gaps);
    restored_items_ = c.table.size;
    const double age_s = static_cast<double>(util::WallNanos() - c.created_unix_ns) * 1e-9;
    spdlog::info(
        "replay: restored {} items from {} (snapshot of {:.1f} s ago: {} inserts, {} samples, {} senders) in {:.0f} "
        "ms; transitions sent after it are lost and show as sequence gaps",
        c.table.size, dir_, age_s, c.table.counters.inserts, c.table.counters.samples, c.senders.size(),
        std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    return true;
  }
  const std::string file = (std::filesystem::path(dir_) / kSnapshotFileName).string();
  if (!ignore_bad_snapshot) {
    spdlog::error(
        "replay: refusing to start: the snapshot {} cannot be restored: {}. Move it away, fix the configuration, "
        "or start with --ignore-bad-snapshot to set it aside and start empty",
        file, st.ToString());
    return false;
  }
  std::error_code ec;
  std::filesystem::rename(file, file + ".refused", ec);
  spdlog::warn("replay: IGNORING the snapshot {} that cannot be restored ({}); set aside as {}{}; starting EMPTY", file,
               st.ToString(), file + ".refused", ec ? " (rename failed: " + ec.message() + ")" : "");
  return true;
}

void ReplaySnapshots::Start() {
  thread_ = std::thread([this] { Loop(); });
}

void ReplaySnapshots::Join() {
  if (thread_.joinable()) thread_.join();
}

void ReplaySnapshots::Loop() {
  if (every_s_ <= 0.0) return;  // only on a clean stop
  const auto every = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(every_s_));
  auto next = Clock::now() + every;
  while (!stop_.StopRequested()) {
    std::this_thread::sleep_for(std::min<Clock::duration>(every, 100ms));
    if (Clock::now() < next) continue;
    TakeSnapshot("periodic");
    next = Clock::now() + every;
  }
}

void ReplaySnapshots::TakeSnapshot(const char* why) {
  const auto t0 = Clock::now();
  SnapshotContents c;
  c.layout_hash = layout_hash_;
  c.created_unix_ns = util::WallNanos();
  // The tracker is written under the table's lock (Ingest), so it is read
  // there too: the senders' state at the same instant as the items.
  const ExportStats es = table_->Export(&c.table, [&] {
    c.senders = sequences_->Export();
    c.sequence_gaps = sequences_->gaps();
  });
  SnapshotWriteStats ws;
  const Status st = WriteSnapshot(dir_, c, &ws);
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  util::MutexLock lock(mu_);
  if (!st.ok()) {
    ++counters_.failed;
    spdlog::error("replay: {} snapshot failed ({}); the previous one, if any, stays", why, st.ToString());
    return;
  }
  Counters& sc = counters_;
  ++sc.written;
  sc.last_items = c.table.size;
  sc.last_ms = ms;
  sc.last_stall_ms = es.longest_hold_ms;
  sc.max_stall_ms = std::max(sc.max_stall_ms, es.longest_hold_ms);
  sc.last_unix_ns = c.created_unix_ns;
  spdlog::info(
      "replay: {} snapshot of {} items ({} senders) in {:.0f} ms to {}, longest table stall {:.2f} ms (copy {:.0f} "
      "ms in {} lock holds, {} slots copied on write; {:.1f} MB written in {:.0f} ms)",
      why, c.table.size, c.senders.size(), ms, dir_, es.longest_hold_ms, es.total_ms, es.lock_holds,
      es.copied_by_writers, ws.bytes / 1e6, ws.write_ms);
}

void ReplaySnapshots::AppendStatusJson(std::string* json) const {
  Counters sc;
  {
    util::MutexLock lock(mu_);
    sc = counters_;
  }
  char fields[2048];
  std::snprintf(fields, sizeof fields,
                "\"restored_items\":%lld,"
                "\"snapshots\":%llu,\"failed_snapshots\":%llu,\"last_snapshot_items\":%lld,\"last_snapshot_ms\":%.1f,"
                "\"last_snapshot_stall_ms\":%.3f,\"max_snapshot_stall_ms\":%.3f,\"last_snapshot_unix_ns\":%llu",
                static_cast<long long>(restored_items_), static_cast<unsigned long long>(sc.written),
                static_cast<unsigned long long>(sc.failed), static_cast<long long>(sc.last_items), sc.last_ms,
                sc.last_stall_ms, sc.max_stall_ms, static_cast<unsigned long long>(sc.last_unix_ns));
  *json += fields;
}

std::string SnapshotDir(const config::Config& config) {
  if (!config.replay().snapshot_dir().empty()) return config.replay().snapshot_dir();
  return (std::filesystem::path(config.run().run_dir()) / "replay_snapshot").string();
}

}  // namespace dtd3::replay
