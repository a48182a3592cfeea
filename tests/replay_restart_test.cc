// A replay server SIGKILLed in a running cluster and restarted restores its
// snapshot (docs/REPLAY_SNAPSHOT.md): it comes back with at least the
// snapshot's items, the learner logs that it waits and then trains on, and
// the transitions that arrived after the snapshot are the loss, reported.
// Real processes on a DDS domain and namespace of the test's own; every
// wait bounded.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/supervisor.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

using namespace std::chrono_literals;

int CountInFile(const std::string& path, const std::string& text) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  int n = 0;
  for (size_t at = all.find(text); at != std::string::npos; at = all.find(text, at + 1)) ++n;
  return n;
}

// Parameter: the participant profile. `shm` is the default a user runs;
// SIGKILL must not hang a peer there either (data-sharing is off on every
// endpoint, and a restarted process takes shared-memory ports no killed one
// left: docs/QOS.md "Data-sharing", "Shared-memory ports of a killed process").
class ReplayRestartClusterTest : public ClusterFixture<::testing::TestWithParam<std::string>> {};

TEST_P(ReplayRestartClusterTest, KilledReplayServerRestoresItsSnapshotAndTrainingContinues) {
  TestRun run("replay_restart_" + GetParam());
  std::vector<std::string> overrides = FastClusterSettings();
  overrides.insert(overrides.end(), {"replay.snapshot_every_s=1", "transport.participant_profile=" + GetParam()});
  const std::string config = run.WriteConfig("s1d1", overrides);
  const std::string replay_log = run.dir + "/logs/replay-0.log";
  const std::string learner_log = run.dir + "/logs/learner-0.log";
  StatusWatcher status(run.config.transport());
  sup_.Start("replay", false, Role("replay", config));
  sup_.Start("learner", false, Role("learner", config));
  auto actor = Role("actor", config);
  actor.insert(actor.end(), {"--actor-id", "0"});
  sup_.Start("actor-0", false, actor);

  // Training, and at least two snapshots of a table past min size.
  ASSERT_TRUE(StatusWatcher::WaitFor(
      [&] {
        return status.Number("learner", 0, "updates") >= 50 && status.Number("replay", 0, "snapshots") >= 2 &&
               status.Number("replay", 0, "last_snapshot_items") >= 300;
      },
      90s))
      << "replay: " << status.Latest("replay", 0) << "\nlearner: " << status.Latest("learner", 0);
  // Kill at a (seeded) random moment between two snapshots.
  std::mt19937 rng(9);
  std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 1000)(rng)));
  const double snapshot_items = status.Number("replay", 0, "last_snapshot_items");
  const double inserts_seen = status.Number("replay", 0, "inserts");
  const double max_stall_ms = status.Number("replay", 0, "max_snapshot_stall_ms");
  const std::string kWaits = "replay server lost; waiting for it";
  const int waits_before = CountInFile(learner_log, kWaits);
  const int founds_before = CountInFile(learner_log, "replay server found");
  kill(sup_.children()[0].pid, SIGKILL);
  sup_.Poll();

  // The learner notices and says it waits (the DDS lease is 10 s).
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return CountInFile(learner_log, kWaits) > waits_before; }, 30s))
      << "no wait line in " << learner_log;
  const double updates_while_down = status.Number("learner", 0, "updates");

  sup_.Start("replay-restarted", false, Role("replay", config));
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return LastNumberAfter(replay_log, "restored ") >= 0; }, 30s))
      << "no restore line in " << replay_log;
  const double restored = LastNumberAfter(replay_log, "restored ");
  EXPECT_GE(restored, snapshot_items) << "fewer items than the last snapshot seen before the kill";
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("replay", 0, "restored_items") == restored; }, 30s))
      << status.Latest("replay", 0);
  const double restored_inserts = LastNumberAfter(replay_log, "s ago: ");  // inserts counted in the snapshot

  // Training goes on: the learner finds the server again and keeps updating.
  EXPECT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("learner", 0, "updates") >= updates_while_down + 100; },
                                     60s))
      << "learner: " << status.Latest("learner", 0) << "\nreplay: " << status.Latest("replay", 0);
  EXPECT_GT(CountInFile(learner_log, "replay server found"), founds_before);
  // The actor's batches are stored again, and what it sent while the server
  // was down (or after the snapshot) shows up as a sequence gap.
  EXPECT_TRUE(StatusWatcher::WaitFor(
      [&] { return status.Number("replay", 0, "inserts") >= restored_inserts + 1000; }, 60s))
      << status.Latest("replay", 0);
  const double gap_batches = status.Number("replay", 0, "gap_batches");
  // What was lost: at least the inserts seen before the kill that are not in
  // the snapshot; the gap counts those plus what the actor sent while the
  // server was down.
  const double lost_stored = inserts_seen - restored_inserts;
  RecordProperty("restored_items", std::to_string(restored));
  RecordProperty("snapshot_items_seen_before_kill", std::to_string(snapshot_items));
  RecordProperty("stored_after_snapshot_lost", std::to_string(lost_stored));
  RecordProperty("gap_batches_after_restart", std::to_string(gap_batches));
  RecordProperty("max_snapshot_stall_ms", std::to_string(max_stall_ms));
  std::printf(
      "replay restart: restored %.0f items (last snapshot seen before the kill: %.0f); stored after that snapshot and "
      "lost: >= %.0f transitions; sequence gap after restart: %.0f batches of 32 (= %.0f transitions sent but not "
      "stored); longest snapshot stall before the kill %.3f ms\n",
      restored, snapshot_items, lost_stored, gap_batches, gap_batches * 32, max_stall_ms);
  // A snapshot never holds more than what was stored before the kill, and
  // at most one snapshot period (1 s at <= 1500 steps/s, with slack) was lost.
  EXPECT_LE(restored_inserts, inserts_seen + 3000);
  EXPECT_LE(lost_stored, 3000);
  EXPECT_GE(gap_batches, 0);
  sup_.Poll();
  EXPECT_TRUE(sup_.children()[1].running) << "learner died";
  EXPECT_TRUE(sup_.children()[2].running) << "actor died";
}

INSTANTIATE_TEST_SUITE_P(Profiles, ReplayRestartClusterTest, ::testing::Values("shm", "udp"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace dtd3::testing
