// Prometheus metrics and `dtd3 monitor` against real processes: a role's
// /metrics answers with its status counters, a taken --metrics-port stops
// the role at start with exit status 2, a real Prometheus server (Debian's
// `prometheus`) scrapes a running cluster and returns a counter through its
// query API, and `dtd3 monitor --once --json` sees every process with a
// numeric policy lag. Each test has its own DDS domain and namespace, its
// own ports, and every wait is bounded.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "app/supervisor.h"
#include "common/metrics/metrics_server.h"
#include "common/util/json_fields.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

using namespace std::chrono_literals;

const std::vector<std::string>& kFast = FastClusterSettings();

constexpr const char* kPrometheus = "/usr/bin/prometheus";

// A port free on 127.0.0.1 now (the kernel's choice; another process could
// take it before we do, which would fail the test loudly, not silently).
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    if (fd >= 0) close(fd);
    return -1;
  }
  close(fd);
  return ntohs(addr.sin_port);
}

// GET http://127.0.0.1:port/path, "" on any failure.
std::string HttpGet(int port, const std::string& path) {
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(1, 0);
  client.set_read_timeout(2, 0);
  auto res = client.Get(path.c_str());
  return res && res->status == 200 ? res->body : "";
}

// The value of the first sample of a Prometheus instant-query answer
// ({"data":{"result":[{"metric":{..},"value":[t,"42"]}]}}), or -1.
double FirstQueryValue(const std::string& answer) {
  const auto at = answer.find("\"value\":[");
  if (at == std::string::npos) return -1;
  const auto quote = answer.find('"', answer.find(',', at));
  if (quote == std::string::npos) return -1;
  return std::strtod(answer.c_str() + quote + 1, nullptr);
}


class MetricsClusterTest : public ClusterFixture<> {
 protected:
  // `dtd3 <role>` serving its metrics on 127.0.0.1:`metrics_port`.
  static std::vector<std::string> Role(const std::string& role, const std::string& config, int metrics_port) {
    return {DtdBin(),          role, "--config", config, "--metrics-port", std::to_string(metrics_port),
            "--metrics-address", "127.0.0.1"};
  }
};

TEST_F(MetricsClusterTest, ReplayServesItsStatusCountersOnMetricsPort) {
  TestRun run("metrics_replay");
  const std::string config = run.WriteConfig("s1d1", kFast);
  const int port = FreePort();
  ASSERT_GT(port, 0);
  sup_.Start("replay", true, Role("replay", config, port));
  std::string body;
  const bool served = StatusWatcher::WaitFor(
      [&] {
        body = HttpGet(port, "/metrics");
        return body.find("dtd3_replay_inserted_total{") != std::string::npos;
      },
      30s);
  ASSERT_TRUE(served) << "last answer: " << body;
  EXPECT_NE(body.find("# TYPE dtd3_replay_inserted_total counter\n"), std::string::npos) << body;
  EXPECT_NE(body.find("# TYPE dtd3_replay_items gauge\n"), std::string::npos) << body;
  EXPECT_NE(body.find("dtd3_replay_rejected_total{role=\"replay\",id=\"0\",host=\""), std::string::npos) << body;
  EXPECT_NE(body.find(",reason=\"sequence\"} 0\n"), std::string::npos) << body;
}

TEST_F(MetricsClusterTest, TakenMetricsPortStopsTheRoleAtStartWithExitTwo) {
  TestRun run("metrics_taken");
  const std::string config = run.WriteConfig("s1d1", kFast);
  auto squatter = metrics::MetricsServer::Start("127.0.0.1", 0, [] { return std::string(); });
  ASSERT_TRUE(squatter.ok()) << squatter.status();
  const std::string port = std::to_string((*squatter)->port());
  for (const std::string role : {"replay", "actor"}) {
    const Result r = RunDtd3(role + " --config " + config + " --metrics-address 127.0.0.1 --metrics-port " + port);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("--metrics-port (" + port + "): cannot listen on 127.0.0.1:" + port), std::string::npos)
        << r.output;
  }
}

TEST_F(MetricsClusterTest, PrometheusScrapesARunningClusterAndQueriesACounter) {
  if (access(kPrometheus, X_OK) != 0) {
    GTEST_SKIP() << kPrometheus << " not found: install Debian's 'prometheus' package (deploy/install_deps.sh)";
  }
  TestRun run("metrics_prometheus");
  const std::string config = run.WriteConfig("s1d1", kFast);
  const int replay_port = FreePort(), learner_port = FreePort(), actor_port = FreePort(), prom_port = FreePort();
  ASSERT_TRUE(replay_port > 0 && learner_port > 0 && actor_port > 0 && prom_port > 0);
  sup_.Start("replay", true, Role("replay", config, replay_port));
  sup_.Start("learner", true, Role("learner", config, learner_port));
  auto actor = Role("actor", config, actor_port);
  actor.insert(actor.end(), {"--actor-id", "0"});
  sup_.Start("actor-0", false, actor);

  const std::string prom_config = run.dir + "/prometheus.yml";
  {
    std::ofstream out(prom_config);
    out << "global:\n  scrape_interval: 500ms\n  scrape_timeout: 400ms\n"
        << "scrape_configs:\n  - job_name: dtd3\n    static_configs:\n      - targets: ['127.0.0.1:" << replay_port
        << "', '127.0.0.1:" << learner_port << "', '127.0.0.1:" << actor_port << "']\n";
  }
  sup_.Start("prometheus", false,
             {kPrometheus, "--config.file=" + prom_config, "--storage.tsdb.path=" + run.dir + "/prometheus-data",
              "--web.listen-address=127.0.0.1:" + std::to_string(prom_port), "--log.level=warn"});

  double inserted = -1, env_steps = -1;
  std::string answer;
  const bool scraped = StatusWatcher::WaitFor(
      [&] {
        answer = HttpGet(prom_port, "/api/v1/query?query=dtd3_replay_inserted_total");
        inserted = FirstQueryValue(answer);
        env_steps = FirstQueryValue(HttpGet(prom_port, "/api/v1/query?query=dtd3_actor_env_steps_total"));
        return inserted > 0 && env_steps > 0;
      },
      45s);
  ASSERT_TRUE(scraped) << "inserted " << inserted << ", env steps " << env_steps << "; last answer: " << answer
                       << "\nreplay /metrics:\n"
                       << HttpGet(replay_port, "/metrics");
  EXPECT_NE(answer.find("\"job\":\"dtd3\""), std::string::npos) << answer;
  EXPECT_NE(answer.find("\"role\":\"replay\""), std::string::npos) << answer;
}

TEST_F(MetricsClusterTest, MonitorOnceJsonShowsEveryProcessWithPolicyLag) {
  TestRun run("metrics_monitor");
  const std::string config = run.WriteConfig("s1d1", kFast);
  StatusWatcher status(run.config.transport());
  sup_.Start("replay", true, {DtdBin(), "replay", "--config", config});
  sup_.Start("learner", true, {DtdBin(), "learner", "--config", config});
  sup_.Start("actor-0", false, {DtdBin(), "actor", "--config", config, "--actor-id", "0"});
  ASSERT_TRUE(StatusWatcher::WaitFor(
      [&] { return status.Number("learner", 0, "weights_version") >= 2 && status.Number("actor", 0, "policy_version") >= 1; },
      90s))
      << "learner: " << status.Latest("learner", 0) << "\nactor: " << status.Latest("actor", 0);

  const Result r = RunDtd3Stdout("monitor --once --json --config " + config, 60);
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string& j = r.output;
  EXPECT_EQ(j.find('\n'), j.size() - 1) << "one JSON object on one line: " << j;
  for (const std::string role : {"learner", "replay", "actor"}) {
    EXPECT_NE(j.find("{\"role\":\"" + role + "\",\"id\":0,\"host\":"), std::string::npos) << role << ": " << j;
  }
  const auto lag_at = j.find("\"policy_lag\":");
  ASSERT_NE(lag_at, std::string::npos) << j;
  const char* lag = j.c_str() + lag_at + std::string("\"policy_lag\":").size();
  char* end = nullptr;
  const double value = std::strtod(lag, &end);
  EXPECT_NE(end, lag) << "numeric lag expected: " << j;
  EXPECT_GE(value, 0) << j;
  EXPECT_EQ(j.find("\"lost\":true"), std::string::npos) << j;
  EXPECT_NE(j.find("\"lost\":0,"), std::string::npos) << j;

  // Nothing of this run heard on another namespace: exit status 1.
  const Result none = RunDtd3Stdout("monitor --once --json --wait 1 --config " + config +
                                        " --set transport.run_namespace=nobody_" + std::to_string(getpid()),
                                    30);
  EXPECT_EQ(none.status, 1) << none.output;
  EXPECT_NE(none.output.find("\"processes\":[]"), std::string::npos) << none.output;
}

}  // namespace
}  // namespace dtd3::testing
