// Restarts and process identity with real processes: `dtd3 launch` starts a
// SIGKILLed actor again as a new incarnation, gives up when its restarts are
// exhausted, and two actors with one --actor-id are two senders. Each test
// has its own DDS domain and namespace; every wait is bounded.
//
// These kill tests run over UDP, the profile between hosts; the SIGKILLs
// under the default shared-memory profile are in cluster_test.cc (learner)
// and replay_restart_test.cc (replay server, both profiles).
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "app/supervisor.h"
#include "common/util/json_fields.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

using namespace std::chrono_literals;

// The fast cluster settings over UDP.
const std::vector<std::string> kFast = [] {
  std::vector<std::string> s = FastClusterSettings();
  s.push_back("transport.participant_profile=udp");
  return s;
}();

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class RestartClusterTest : public ClusterFixture<> {};

// SIGKILL one of two actors at a (seeded) random moment: launch starts it
// again after its back-off as a new incarnation, whose batches the replay
// server takes from seq_no 0 without a gap or a rejection, and which runs
// the learner's current weights within a second of starting. Training
// reaches its budget and launch exits 0.
// Lost: what the killed process had produced but not yet had acknowledged
// (at most its unsent batch and its DDS queue); nothing else.
TEST_F(RestartClusterTest, LaunchRestartsAKilledActorAsANewIncarnationWithCurrentWeights) {
  TestRun run("restart");
  std::vector<std::string> overrides = kFast;
  // The insert credits tie the actors to the learner: 20k env steps take
  // ~10 s on an idle machine and ~110 s on one loaded by two training runs
  // (170-190 env steps/s); the kill and the restart come in the first ~10 s.
  overrides.push_back("run.budget_env_steps=20000");
  const std::string config = run.WriteConfig("s1d1", overrides);
  StatusWatcher status(run.config.transport());
  const int launch = sup_.Start("launch", true, {DtdBin(), "launch", "--actors", "2", "--config", config});

  ASSERT_TRUE(StatusWatcher::WaitFor(
      [&] {
        return status.Number("actor", 1, "transitions_sent") > 0 && status.Number("actor", 0, "transitions_sent") > 0 &&
               status.Number("learner", 0, "weights_version") >= 1;
      },
      60s))
      << "actor 1: " << status.Latest("actor", 1) << "\nlearner: " << status.Latest("learner", 0);
  std::mt19937 rng(20240917);
  const auto delay = std::chrono::milliseconds(std::uniform_int_distribution<int>(200, 2500)(rng));
  std::this_thread::sleep_for(delay);  // the random moment, not a wait for a condition
  const ProcessIdentity old = status.Identity("actor", 1);
  ASSERT_GT(old.pid, 0u);
  const double version_at_kill = status.Number("learner", 0, "weights_version");
  ASSERT_EQ(kill(static_cast<pid_t>(old.pid), SIGKILL), 0) << "pid " << old.pid;
  const auto killed = std::chrono::steady_clock::now();

  // A new incarnation of actor 1 reports.
  ASSERT_TRUE(StatusWatcher::WaitFor(
      [&] {
        const ProcessIdentity now = status.Identity("actor", 1);
        return now.pid != old.pid && now.incarnation != old.incarnation && now.pid != 0;
      },
      30s))
      << "actor 1 was not restarted; launch log:\n"
      << ReadFile(run.dir + "/logs/launch-0.log");
  const ProcessIdentity fresh = status.Identity("actor", 1);
  RecordProperty("restart_after_kill_s",
                 std::to_string(std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count()));
  // Current weights within 1 s of its start.
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("actor", 1, "first_weights_ms") >= 0; }, 20s))
      << status.Latest("actor", 1);
  EXPECT_LT(status.Number("actor", 1, "first_weights_ms"), 1000.0) << status.Latest("actor", 1);
  EXPECT_GE(status.Number("actor", 1, "policy_version"), version_at_kill) << status.Latest("actor", 1);
  // The replay server stores the new incarnation's batches: no sequence
  // rejection, no gap; three senders seen, two live.
  ASSERT_TRUE(StatusWatcher::WaitFor(
      [&] {
        return status.Number("replay", 0, "senders_seen") == 3 && status.Number("replay", 0, "senders") == 2 &&
               status.Number("actor", 1, "transitions_sent") > 0;
      },
      20s))
      << status.Latest("replay", 0);
  const std::string replay = status.Latest("replay", 0);
  EXPECT_EQ(status.Number("replay", 0, "sequence"), 0) << replay;
  EXPECT_EQ(status.Number("replay", 0, "rejected"), 0) << replay;
  EXPECT_EQ(status.Number("replay", 0, "gap_batches"), 0) << replay;
  EXPECT_NE(replay.find("\"1/" + fresh.host + "/" + std::to_string(fresh.pid) + "/"), std::string::npos) << replay;

  // Training reaches its budget; launch exits 0 on its own.
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return !sup_.Poll().empty() || !sup_.children()[launch].running; }, 150s))
      << "launch did not finish; actor 0: " << status.Latest("actor", 0) << "\nactor 1: " << status.Latest("actor", 1);
  EXPECT_EQ(sup_.children()[launch].exit_code, 0);
  const std::string log = ReadFile(run.dir + "/logs/launch-0.log");
  EXPECT_NE(log.find("actor-1 (pid " + std::to_string(old.pid) + ") killed by signal 9"), std::string::npos) << log;
  EXPECT_NE(log.find("restart 1/5 in 0.5 s"), std::string::npos) << log;
  EXPECT_NE(log.find("env step budget reached"), std::string::npos) << log;
  EXPECT_TRUE(EveryStatusRecorded(run.dir + "/metrics.jsonl"));
  // Both lives of actor 1 are in the run's metrics.
  int actor1_lives = 0;
  for (const auto& [process, seqs] : StatusSeqsByProcess(run.dir + "/metrics.jsonl")) {
    actor1_lives += process.rfind("\"actor\"/1/", 0) == 0 ? 1 : 0;
  }
  EXPECT_EQ(actor1_lives, 2);
}

// The learner SIGKILLed under launch: launch starts it again, it resumes
// from its checkpoint and the running actor takes its new weights.
// Lost: the updates since the last checkpoint (checkpoint_every_s 1 here).
TEST_F(RestartClusterTest, LaunchRestartsAKilledLearnerThatResumesFromItsCheckpoint) {
  TestRun run("relaunch");
  std::vector<std::string> overrides = kFast;
  overrides.push_back("learner.checkpoint_every_s=1");
  const std::string config = run.WriteConfig("s1d1", overrides);
  StatusWatcher status(run.config.transport());
  const int launch = sup_.Start("launch", true, {DtdBin(), "launch", "--actors", "1", "--config", config});
  const std::string manifest = run.dir + "/checkpoint/manifest.txt";
  ASSERT_TRUE(StatusWatcher::WaitFor(
      [&] {
        return status.Number("learner", 0, "updates") >= 200 && status.Number("actor", 0, "policy_version") >= 2 &&
               LastNumberAfter(manifest, "updates ") > 0;
      },
      90s))
      << "learner: " << status.Latest("learner", 0) << "\nactor: " << status.Latest("actor", 0);
  // Kill at a (seeded) random moment within the next second.
  std::mt19937 rng(11);
  std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 1000)(rng)));
  const ProcessIdentity old = status.Identity("learner", 0);
  ASSERT_EQ(kill(static_cast<pid_t>(old.pid), SIGKILL), 0);
  const double checkpointed_updates = LastNumberAfter(manifest, "updates ");
  ASSERT_TRUE(StatusWatcher::WaitFor(
      [&] {
        const ProcessIdentity now = status.Identity("learner", 0);
        return now.pid != old.pid && now.incarnation > old.incarnation &&
               status.Number("learner", 0, "weights_version") >= 1;
      },
      60s))
      << "learner not restarted; launch log:\n"
      << ReadFile(run.dir + "/logs/launch-0.log");
  EXPECT_GE(status.Number("learner", 0, "updates"), checkpointed_updates) << status.Latest("learner", 0);
  const double incarnation = status.Number("learner", 0, "weights_incarnation");
  EXPECT_TRUE(
      StatusWatcher::WaitFor([&] { return status.Number("actor", 0, "policy_incarnation") == incarnation; }, 1400ms))
      << status.Latest("actor", 0);
  const double updates = status.Number("learner", 0, "updates");
  EXPECT_TRUE(StatusWatcher::WaitFor([&] { return status.Number("learner", 0, "updates") >= updates + 100; }, 60s))
      << status.Latest("learner", 0);

  kill(sup_.children()[launch].pid, SIGINT);
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return !sup_.Poll().empty() || !sup_.children()[launch].running; }, 60s));
  EXPECT_EQ(sup_.children()[launch].exit_code, 0);
  const std::string log = ReadFile(run.dir + "/logs/launch-0.log");
  EXPECT_NE(log.find("learner (pid " + std::to_string(old.pid) + ") killed by signal 9 (Killed); restart 1/5 in 0.5 s"),
            std::string::npos)
      << log;
  EXPECT_TRUE(EveryStatusRecorded(run.dir + "/metrics.jsonl"));
}

// --max-restarts 0: the first death exhausts the restarts; with no actor
// left the run stops and launch says why, exit status 1.
TEST_F(RestartClusterTest, LaunchFailsClearlyWhenRestartsAreExhausted) {
  TestRun run("exhausted");
  const std::string config = run.WriteConfig("s1d1", kFast);
  StatusWatcher status(run.config.transport());
  const int launch =
      sup_.Start("launch", true, {DtdBin(), "launch", "--actors", "1", "--max-restarts", "0", "--config", config});
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return status.Identity("actor", 0).pid != 0; }, 60s));
  const ProcessIdentity actor = status.Identity("actor", 0);
  ASSERT_EQ(kill(static_cast<pid_t>(actor.pid), SIGKILL), 0);
  ASSERT_TRUE(StatusWatcher::WaitFor([&] { return !sup_.Poll().empty() || !sup_.children()[launch].running; }, 60s))
      << "launch kept running with no actor";
  EXPECT_EQ(sup_.children()[launch].exit_code, 1);
  const std::string log = ReadFile(run.dir + "/logs/launch-0.log");
  EXPECT_NE(log.find("actor-0 (pid " + std::to_string(actor.pid) +
                     ") killed by signal 9 (Killed); restarts exhausted (1 deaths within 60 s, --max-restarts 0)"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("run failed (no actor left running)"), std::string::npos) << log;
}

// Two actor processes started with the same --actor-id (as two hosts would)
// are two senders: both stored and counted, neither's batches rejected.
TEST_F(RestartClusterTest, TwoActorsWithOneIdAreBothCounted) {
  TestRun run("dupid");
  const std::string config = run.WriteConfig("s1d1", kFast);
  StatusWatcher status(run.config.transport());
  sup_.Start("replay", true, Role("replay", config));
  sup_.Start("learner", true, Role("learner", config));
  for (const char* name : {"actor-0a", "actor-0b"}) {
    auto a = Role("actor", config);
    a.insert(a.end(), {"--actor-id", "0"});
    sup_.Start(name, false, a);
  }
  const auto pid_a = static_cast<uint32_t>(sup_.children()[2].pid);
  const auto pid_b = static_cast<uint32_t>(sup_.children()[3].pid);
  // Each process's own entry in the replay status grows.
  auto inserts_of = [](const std::string& replay, uint32_t pid) {
    const auto at = replay.find("/" + std::to_string(pid) + "/");
    if (at == std::string::npos) return -1.0;
    return std::strtod(replay.c_str() + replay.find("\":", at) + 2, nullptr);
  };
  ASSERT_TRUE(StatusWatcher::WaitFor(
      [&] {
        const std::string replay = status.Latest("replay", 0);
        return inserts_of(replay, pid_a) >= 500 && inserts_of(replay, pid_b) >= 500 &&
               util::JsonNumber(replay, "senders") == 2;
      },
      60s))
      << status.Latest("replay", 0);
  const std::string replay = status.Latest("replay", 0);
  EXPECT_EQ(util::JsonNumber(replay, "senders_seen"), 2) << replay;
  EXPECT_EQ(util::JsonNumber(replay, "rejected"), 0) << replay;
  EXPECT_EQ(util::JsonNumber(replay, "gap_batches"), 0) << replay;
  // inserts_by_actor adds both up (one status, one snapshot).
  EXPECT_EQ(util::JsonNumber(replay, "0"), inserts_of(replay, pid_a) + inserts_of(replay, pid_b)) << replay;
  const std::string log = ReadFile(run.dir + "/logs/replay-0.log");
  EXPECT_NE(log.find("counted as separate senders"), std::string::npos) << log;
}

}  // namespace
}  // namespace dtd3::testing
