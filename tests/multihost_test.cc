// More than one host, emulated with network namespaces: three namespaces
// ("hosts") joined by veth pairs to a bridge (in a fourth namespace, the switch),
// every participant on the UDP profile and discovering its peers through a
// Fast DDS discovery server (`fastdds discovery`), no multicast:
//
//   host A (10.N.M.1): fastdds discovery -i 0 -l 10.N.M.1 -p 11811, dtd3 replay, dtd3 learner
//   host B (10.N.M.2): dtd3 actor --actor-id 0
//   host C (10.N.M.3): dtd3 actor --actor-id 1
//   the test (10.N.M.254, its own port on the switch): a status watcher, a discovery client too
//
// Training progresses; then host C's link goes down for 5 s: actor 0 keeps
// inserting and the learner keeps updating while actor 1's inserts stop;
// after link-up actor 1 inserts again and runs weights at least as new as the
// learner's at that moment (the weights topic is transient-local,
// docs/QOS.md). Every wait is bounded; the namespaces, links and processes
// are removed even when an assertion fails. Skips (with the reason) when not
// root, when `fastdds` or `ip` is missing or namespaces cannot be created.
// docs/MULTIHOST.md has the numbers this test measures.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/supervisor.h"
#include "common/util/json_fields.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr int kDiscoveryPort = 11811;  // `fastdds discovery` default

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The first executable `name` in PATH (or the usual sbin directories), "" if none.
std::string FindProgram(const std::string& name) {
  std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  path += ":/usr/sbin:/sbin:/usr/bin:/bin";
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// Three namespaces on one bridge, named after the test's pid so parallel or
// leftover runs never collide; everything is removed by the destructor, and
// whatever still runs inside a namespace is killed first (only processes this
// test started can be in it). The bridge sits in a fourth namespace (the
// "switch"), not in the test's own: bridged traffic then never meets the
// test machine's firewall (with br_netfilter, a Docker host's FORWARD DROP
// would drop it); the test's namespace joins the switch by one more veth.
class VirtualHosts {
 public:
  static constexpr int kHosts = 3;  // A, B, C

  VirtualHosts(const std::string& ip, const std::string& log) : ip_(ip), log_(log) {
    const int pid = static_cast<int>(getpid());
    tag_ = "d3" + std::to_string(pid % 10000000);  // interface names stay <= 15 characters
    subnet_ = "10." + std::to_string(200 + pid % 50) + "." + std::to_string((pid / 50) % 250);
    for (int i = 0; i < kHosts; ++i) ns_.push_back("dtd3_" + std::to_string(pid) + "_" + std::string(1, char('a' + i)));
    switch_ = "dtd3_" + std::to_string(pid) + "_sw";
  }
  ~VirtualHosts() { TearDown(); }
  VirtualHosts(const VirtualHosts&) = delete;
  VirtualHosts& operator=(const VirtualHosts&) = delete;

  // Builds the network; "" on success, else the failing command and its output.
  std::string SetUp() {
    std::vector<std::string> all = ns_;
    all.push_back(switch_);
    for (const auto& ns : all) {
      if (!Ip("netns add " + ns)) return "ip netns add " + ns + " failed: " + last_output_;
      created_ns_.push_back(ns);
    }
    const std::string sw = "-n " + switch_ + " ";
    if (!Ip(sw + "link add br0 type bridge") || !Ip(sw + "link set br0 up")) return Failed();
    for (int i = 0; i < kHosts; ++i) {
      const std::string& ns = ns_[static_cast<size_t>(i)];
      const std::string inner = tag_ + "n" + std::to_string(i);
      if (!Ip("link add " + SwitchPort(i) + " type veth peer name " + inner) ||
          !Ip("link set " + SwitchPort(i) + " netns " + switch_) || !Ip("link set " + inner + " netns " + ns) ||
          !Ip(sw + "link set " + SwitchPort(i) + " master br0") || !Ip(sw + "link set " + SwitchPort(i) + " up") ||
          !Ip("-n " + ns + " link set lo up") || !Ip("-n " + ns + " addr add " + Address(i) + "/24 dev " + inner) ||
          !Ip("-n " + ns + " link set " + inner + " up")) {
        return Failed();
      }
    }
    // The test's own port on the switch.
    const std::string mine = tag_ + "r", port = tag_ + "s";
    if (!Ip("link add " + mine + " type veth peer name " + port)) return Failed();
    own_link_ = mine;
    if (!Ip("link set " + port + " netns " + switch_) || !Ip(sw + "link set " + port + " master br0") ||
        !Ip(sw + "link set " + port + " up") || !Ip("addr add " + Address(-1) + "/24 dev " + mine) ||
        !Ip("link set " + mine + " up")) {
      return Failed();
    }
    return "";
  }

  // The namespace of host i, its address (i = -1: the test's own).
  const std::string& Namespace(int i) const { return ns_.at(static_cast<size_t>(i)); }
  std::string Address(int i) const { return subnet_ + "." + std::to_string(i < 0 ? 254 : i + 1); }
  // Host i's port on the switch: down = host i's cable pulled.
  std::string SwitchPort(int i) const { return tag_ + "h" + std::to_string(i); }
  bool SetLink(int i, bool up) {
    return Ip("-n " + switch_ + " link set " + SwitchPort(i) + (up ? " up" : " down"));
  }

  // `argv` run inside host i's namespace.
  std::vector<std::string> In(int i, std::vector<std::string> argv) const {
    argv.insert(argv.begin(), {ip_, "netns", "exec", Namespace(i)});
    return argv;
  }

 private:
  std::string Failed() const { return "ip " + last_command_ + " failed: " + last_output_; }

  bool Ip(const std::string& args) {
    last_command_ = args;
    const std::string out = log_ + ".cmd";
    const int status = std::system((ip_ + " " + args + " >" + out + " 2>&1").c_str());
    last_output_ = ReadFile(out);
    std::ofstream(log_, std::ios::app) << "$ ip " << args << "\n" << last_output_;
    return status == 0;
  }

  void TearDown() {
    for (const auto& ns : created_ns_) {
      // What still runs in the namespace (a process that ignored SIGTERM, the
      // discovery server python's child) is ours: kill it by pid.
      Ip("netns pids " + ns);
      std::stringstream pids(last_output_);
      for (long pid; pids >> pid;) kill(static_cast<pid_t>(pid), SIGKILL);
    }
    // Deleting the switch removes the bridge and every veth pair with it.
    for (const auto& ns : created_ns_) Ip("netns del " + ns);
    created_ns_.clear();
    if (!own_link_.empty() && Ip("link show " + own_link_)) Ip("link del " + own_link_);
    own_link_.clear();
  }

  std::string ip_, log_, tag_, subnet_, switch_;
  std::vector<std::string> ns_;
  std::vector<std::string> created_ns_;
  std::string own_link_;
  std::string last_command_, last_output_;
};

class MultiHostTest : public ::testing::Test {
 protected:
  void TearDown() override {
    sup_.Stop("", 10s);
    hosts_.reset();  // after every process is gone
  }
  std::unique_ptr<VirtualHosts> hosts_;
  app::Supervisor sup_;
};

// The replay server's insert count for --actor-id `id` (inserts_by_actor).
double InsertsOf(const StatusWatcher& status, int id) {
  const std::string replay = status.Latest("replay", 0);
  const auto at = replay.find("\"inserts_by_actor\":{");
  if (at == std::string::npos) return -1;
  return util::JsonNumber(replay.substr(at, replay.find('}', at) - at), std::to_string(id), -1);
}

TEST_F(MultiHostTest, ActorsOnTwoHostsTrainThroughADiscoveryServerAndOneRejoinsAfterItsLinkWasDown) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to create network namespaces (ip netns add)";
  const std::string ip = FindProgram("ip");
  if (ip.empty()) GTEST_SKIP() << "`ip` (iproute2) not found; deploy/install_deps.sh installs it";
  const std::string fastdds = FindProgram("fastdds");
  if (fastdds.empty()) GTEST_SKIP() << "`fastdds` (package fastdds-tools) not found; deploy/install_deps.sh installs it";

  TestRun run("multihost");
  hosts_ = std::make_unique<VirtualHosts>(ip, run.dir + "/network.log");
  const std::string problem = hosts_->SetUp();
  if (!problem.empty()) GTEST_SKIP() << "cannot create network namespaces here (" << problem << ")";
  VirtualHosts& net = *hosts_;

  const std::string server = net.Address(0) + ":" + std::to_string(kDiscoveryPort);
  std::vector<std::string> overrides = FastClusterSettings();
  overrides.insert(overrides.end(),
                   {"transport.participant_profile=udp", "transport.discovery_server=" + server});
  const std::string config = run.WriteConfig("s1d1", overrides);

  // Host A: the discovery server first (clients ping it every 450 ms until it answers anyway).
  sup_.Start("discovery", true,
             net.In(0, {fastdds, "discovery", "-i", "0", "-l", net.Address(0), "-p", std::to_string(kDiscoveryPort)}));
  sup_.Start("replay", true, net.In(0, {DtdBin(), "replay", "--config", config}));
  sup_.Start("learner", true, net.In(0, {DtdBin(), "learner", "--config", config}));
  for (int id : {0, 1}) {
    sup_.Start("actor-" + std::to_string(id), false,
               net.In(1 + id, {DtdBin(), "actor", "--config", config, "--actor-id", std::to_string(id)}));
  }
  StatusWatcher status(run.config.transport());  // from the test's namespace: a fourth "host"
  const auto started = Clock::now();
  auto logs = [&] {
    std::string all;
    for (const char* name : {"replay-0", "learner-0", "actor-0", "actor-1"}) {
      all += std::string("--- ") + name + ".log (tail)\n";
      const std::string log = ReadFile(run.dir + "/logs/" + name + ".log");
      all += log.substr(log.size() > 1500 ? log.size() - 1500 : 0);
    }
    return all + "--- network\n" + ReadFile(run.dir + "/network.log");
  };

  // 1. Training progresses with both actors, each on its own host.
  ASSERT_TRUE(StatusWatcher::WaitFor(
      [&] {
        return status.Number("learner", 0, "updates") >= 200 && InsertsOf(status, 0) >= 500 &&
               InsertsOf(status, 1) >= 500 && status.Number("actor", 1, "policy_version") >= 1;
      },
      120s))
      << "replay: " << status.Latest("replay", 0) << "\nlearner: " << status.Latest("learner", 0)
      << "\nactor 1: " << status.Latest("actor", 1) << "\n"
      << logs();
  const double training_s = Seconds(Clock::now() - started);
  // The roles say they use the server.
  EXPECT_NE(ReadFile(run.dir + "/logs/actor-1.log").find("discovery server " + server), std::string::npos);

  // 2. Host C's cable pulled for 5 s (DTD3_MULTIHOST_LINK_DOWN_S changes it,
  // to measure outages longer than the 10 s discovery lease by hand).
  const char* down_env = std::getenv("DTD3_MULTIHOST_LINK_DOWN_S");
  const auto outage = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(down_env != nullptr ? std::max(2.0, std::atof(down_env)) : 5.0));
  ASSERT_TRUE(net.SetLink(2, false)) << ReadFile(run.dir + "/network.log");
  const auto down = Clock::now();
  // What actor 1 had in flight lands (or not) within a second; then its
  // count at the replay server must stand still while the others go on.
  std::this_thread::sleep_for(1500ms);  // the outage itself, not a wait for a condition
  const double a0_down = InsertsOf(status, 0);
  const double a1_down = InsertsOf(status, 1);
  const double updates_down = status.Number("learner", 0, "updates");
  const uint64_t a1_seq_down = status.Identity("actor", 1).seq_no;
  std::this_thread::sleep_until(down + outage);
  const double a0_up = InsertsOf(status, 0);
  const double a1_up = InsertsOf(status, 1);
  const double updates_up = status.Number("learner", 0, "updates");
  const double version_at_up = status.Number("learner", 0, "weights_version");
  EXPECT_EQ(status.Identity("actor", 1).seq_no, a1_seq_down) << "actor 1's statuses still arrive: the link is not down";
  EXPECT_EQ(a1_up, a1_down) << status.Latest("replay", 0);
  EXPECT_GE(a0_up - a0_down, 300) << "actor 0 stalled while actor 1 was cut off: " << status.Latest("replay", 0);
  EXPECT_GE(updates_up - updates_down, 50) << "the learner stalled: " << status.Latest("learner", 0);

  // 3. Link up: actor 1 reports, inserts and runs current weights again.
  ASSERT_TRUE(net.SetLink(2, true)) << ReadFile(run.dir + "/network.log");
  const auto up = Clock::now();
  double status_s = -1, inserts_s = -1, weights_s = -1;
  const bool rejoined = StatusWatcher::WaitFor(
      [&] {
        const double t = Seconds(Clock::now() - up);
        if (status_s < 0 && status.Identity("actor", 1).seq_no > a1_seq_down) status_s = t;
        if (inserts_s < 0 && InsertsOf(status, 1) > a1_up) inserts_s = t;
        if (weights_s < 0 && status.Number("actor", 1, "policy_version") >= version_at_up) weights_s = t;
        return status_s >= 0 && inserts_s >= 0 && weights_s >= 0;
      },
      30s);
  std::printf(
      "multihost: training after %.1f s; link down %.0f s: actor 0 +%.0f inserts, actor 1 +%.0f, learner +%.0f updates; "
      "after link-up actor 1 status in %.2f s, inserts in %.2f s, weights >= v%.0f in %.2f s\n",
      training_s, Seconds(outage), a0_up - a0_down, a1_up - a1_down, updates_up - updates_down, status_s, inserts_s, version_at_up,
      weights_s);
  RecordProperty("rejoin_status_s", std::to_string(status_s));
  RecordProperty("rejoin_inserts_s", std::to_string(inserts_s));
  RecordProperty("rejoin_weights_s", std::to_string(weights_s));
  ASSERT_TRUE(rejoined) << "actor 1: " << status.Latest("actor", 1) << "\nreplay: " << status.Latest("replay", 0)
                        << "\n"
                        << logs();
  EXPECT_GE(status.Number("actor", 1, "policy_version"), version_at_up) << status.Latest("actor", 1);

  // Nobody died, nothing was rejected; the replay server still counts two senders.
  sup_.Poll();
  for (const auto& c : sup_.children()) EXPECT_TRUE(c.running) << c.name << " " << app::DescribeExit(c);
  const std::string replay = status.Latest("replay", 0);
  EXPECT_EQ(util::JsonNumber(replay, "rejected"), 0) << replay;
  EXPECT_EQ(util::JsonNumber(replay, "gap_batches"), 0) << replay;  // reliable: the outage lost nothing
  EXPECT_EQ(util::JsonNumber(replay, "senders"), 2) << replay;
}

}  // namespace
}  // namespace dtd3::testing
