// `dtd3 plot` as a user meets it: on a metrics.jsonl recorded from a real
// `dtd3 launch` run it writes real PNGs and prints their paths; a missing
// run directory or file, an empty file or a malformed line exits with
// status 2 and a message naming the file (and the line).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/plot/png_test_util.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

namespace fs = std::filesystem;

// A fresh directory, removed at the end.
struct TempDir {
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("dtd3_plot_cli_" + name + "_" + std::to_string(getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path path;
};

// The first 60 s of `dtd3 launch --config deploy/configs/easy.textproto
// --actors 1` (12 lines: actor, learner and replay statuses, 5 s apart).
constexpr const char* kRecorded =
    R"jsonl({"time_ns":1797242701147399058,"role":"actor","id":0,"status":{"env_steps":504,"env_steps_per_s":100.0,"episodes":6,"transitions_sent":448,"transitions_unsent":0,"episodes_unsent":0,"policy_version":1,"learner_step":0,"weights_latency_ms":135.158,"weights_applied":1,"weights_rejected":0,"write_retries":0,"first_weights_ms":242.4}}
{"time_ns":1797242701233385259,"role":"learner","id":0,"status":{"updates":0,"updates_per_s":0.0,"busy_fraction":0.000,"samples_consumed":0,"weights_version":1,"critic_loss":0,"actor_loss":0,"mean_q":0,"episodes":6,"episode_return":-209.986,"episode_cost":0.000,"success_rate":0.000,"collision_rate":0.000,"out_of_bounds_rate":1.000,"timeout_rate":0.000,"mean_speed_mps":1.422,"mean_episode_steps":35.3,"rejected_batches":0,"rejected_episodes":0,"expired_requests":0,"unsent_priority_updates":0}}
{"time_ns":1797242701422161394,"role":"replay","id":0,"status":{"inserts_by_actor":{"0":512},"size":512,"inserts":512,"samples":0,"evictions":0,"inserts_per_s":102.0,"samples_per_s":0.0,"rejected":0,"rejected_by_reason":{"layout_hash":0,"dimensions":0,"size":0,"invalid_value":0,"sequence":0},"gap_batches":0,"senders":1,"stale_priority_updates":0,"bad_priority_updates":0,"bad_requests":0,"unsent_batches":0,"beta":0.4000}}
{"time_ns":1797242706187470383,"role":"actor","id":0,"status":{"env_steps":1008,"env_steps_per_s":100.0,"episodes":13,"transitions_sent":960,"transitions_unsent":0,"episodes_unsent":0,"policy_version":1,"learner_step":0,"weights_latency_ms":135.158,"weights_applied":1,"weights_rejected":0,"write_retries":0,"first_weights_ms":242.4}}
{"time_ns":1797242706233501376,"role":"learner","id":0,"status":{"updates":0,"updates_per_s":0.0,"busy_fraction":0.000,"samples_consumed":0,"weights_version":1,"critic_loss":0,"actor_loss":0,"mean_q":0,"episodes":13,"episode_return":-206.305,"episode_cost":0.000,"success_rate":0.000,"collision_rate":0.000,"out_of_bounds_rate":1.000,"timeout_rate":0.000,"mean_speed_mps":1.446,"mean_episode_steps":49.6,"rejected_batches":0,"rejected_episodes":0,"expired_requests":0,"unsent_priority_updates":0}}
{"time_ns":1797242706423762981,"role":"replay","id":0,"status":{"inserts_by_actor":{"0":1024},"size":1024,"inserts":1024,"samples":0,"evictions":0,"inserts_per_s":102.4,"samples_per_s":0.0,"rejected":0,"rejected_by_reason":{"layout_hash":0,"dimensions":0,"size":0,"invalid_value":0,"sequence":0},"gap_batches":0,"senders":1,"stale_priority_updates":0,"bad_priority_updates":0,"bad_requests":0,"unsent_batches":0,"beta":0.4000}}
{"time_ns":1797242711227421149,"role":"actor","id":0,"status":{"env_steps":1512,"env_steps_per_s":100.0,"episodes":17,"transitions_sent":1472,"transitions_unsent":0,"episodes_unsent":0,"policy_version":1,"learner_step":0,"weights_latency_ms":135.158,"weights_applied":1,"weights_rejected":0,"write_retries":0,"first_weights_ms":242.4}}
{"time_ns":1797242711251377773,"role":"learner","id":0,"status":{"updates":0,"updates_per_s":0.0,"busy_fraction":0.000,"samples_consumed":0,"weights_version":1,"critic_loss":0,"actor_loss":0,"mean_q":0,"episodes":17,"episode_return":-207.496,"episode_cost":0.000,"success_rate":0.000,"collision_rate":0.000,"out_of_bounds_rate":1.000,"timeout_rate":0.000,"mean_speed_mps":1.341,"mean_episode_steps":54.4,"rejected_batches":0,"rejected_episodes":0,"expired_requests":0,"unsent_priority_updates":0}}
{"time_ns":1797242711428094673,"role":"replay","id":0,"status":{"inserts_by_actor":{"0":1472},"size":1472,"inserts":1472,"samples":0,"evictions":0,"inserts_per_s":89.5,"samples_per_s":0.0,"rejected":0,"rejected_by_reason":{"layout_hash":0,"dimensions":0,"size":0,"invalid_value":0,"sequence":0},"gap_batches":0,"senders":1,"stale_priority_updates":0,"bad_priority_updates":0,"bad_requests":0,"unsent_batches":0,"beta":0.4000}}
{"time_ns":1797242716254392964,"role":"learner","id":0,"status":{"updates":0,"updates_per_s":0.0,"busy_fraction":0.000,"samples_consumed":0,"weights_version":1,"critic_loss":0,"actor_loss":0,"mean_q":0,"episodes":22,"episode_return":-198.810,"episode_cost":0.000,"success_rate":0.000,"collision_rate":0.000,"out_of_bounds_rate":0.955,"timeout_rate":0.045,"mean_speed_mps":1.346,"mean_episode_steps":69.1,"rejected_batches":0,"rejected_episodes":0,"expired_requests":0,"unsent_priority_updates":0}}
{"time_ns":1797242716267798866,"role":"actor","id":0,"status":{"env_steps":2016,"env_steps_per_s":100.0,"episodes":22,"transitions_sent":1984,"transitions_unsent":0,"episodes_unsent":0,"policy_version":1,"learner_step":0,"weights_latency_ms":135.158,"weights_applied":1,"weights_rejected":0,"write_retries":0,"first_weights_ms":242.4}}
{"time_ns":1797242716431920803,"role":"replay","id":0,"status":{"inserts_by_actor":{"0":1984},"size":1984,"inserts":1984,"samples":0,"evictions":0,"inserts_per_s":102.3,"samples_per_s":0.0,"rejected":0,"rejected_by_reason":{"layout_hash":0,"dimensions":0,"size":0,"invalid_value":0,"sequence":0},"gap_batches":0,"senders":1,"stale_priority_updates":0,"bad_priority_updates":0,"bad_requests":0,"unsent_batches":0,"beta":0.4000}}
)jsonl";

// The first `n` lines of `text`, each with its newline.
std::string FirstLines(const std::string& text, int n) {
  size_t end = 0;
  for (int i = 0; i < n; ++i) {
    const size_t newline = text.find('\n', end);
    if (newline == std::string::npos) return text;
    end = newline + 1;
  }
  return text.substr(0, end);
}

TEST(PlotCliTest, WritesThePngsOfARecordedRunAndPrintsTheirPaths) {
  TempDir dir("recorded");
  std::ofstream(dir.path / "metrics.jsonl") << kRecorded << R"({"time_ns":1,"role":"monitor","id":0,"status":{}})"
                                            << "\n";
  const Result r = RunDtd3("plot " + dir.path.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("13 lines (4 actor, 4 learner, 4 replay statuses), 1 skipped"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("line 13, unknown role 'monitor'"), std::string::npos) << r.output;
  for (const char* name : {"episode_return", "outcome_rates", "episode_cost", "mean_q", "updates_per_s",
                           "mean_speed_mps", "env_steps_per_s", "overview"}) {
    const std::string png = (dir.path / "plots" / (std::string(name) + ".png")).string();
    EXPECT_NE(r.output.find("wrote " + png + "\n"), std::string::npos) << name << "\n" << r.output;
    const auto info = plot::testing::InspectPng(png);
    EXPECT_TRUE(info.signature_ok) << png;
    EXPECT_GE(info.width, 640u) << png;
    EXPECT_GE(info.height, 400u) << png;
    EXPECT_GT(info.non_white, 2000) << png;
  }
}

TEST(PlotCliTest, OutChoosesTheDirectory) {
  TempDir dir("out");
  std::ofstream(dir.path / "metrics.jsonl") << kRecorded;
  const fs::path out = dir.path / "elsewhere" / "curves";
  const Result r = RunDtd3("plot " + dir.path.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::is_regular_file(out / "overview.png")) << r.output;
  EXPECT_FALSE(fs::exists(dir.path / "plots"));
}

struct BadCase {
  std::string name;
  std::string metrics;   // "-" for no metrics.jsonl, "--" for no run directory
  std::string expected;  // after the file's path
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class PlotBadInputTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(PlotBadInputTest, ExitsWithStatusTwoNamingTheFile) {
  TempDir dir(GetParam().name);
  fs::path run = dir.path;
  if (GetParam().metrics == "--") {
    run = dir.path / "no_such_run";
  } else if (GetParam().metrics != "-") {
    std::ofstream(dir.path / "metrics.jsonl") << GetParam().metrics;
  }
  const std::string file = GetParam().metrics == "--" ? run.string() : (run / "metrics.jsonl").string();
  const Result r = RunDtd3("plot " + run.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("dtd3 plot: error: " + file + GetParam().expected), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(run / "plots")) << "no PNG for bad input";
}

INSTANTIATE_TEST_SUITE_P(
    Plot, PlotBadInputTest,
    ::testing::Values(
        BadCase{"missing_dir", "--", ": no such run directory"}, BadCase{"missing_file", "-", ": no such file"},
        BadCase{"empty", "", ": empty (no status lines)"},
        BadCase{"malformed", FirstLines(kRecorded, 3) + "{\"time_ns\":12,\"role\":\"actor\",}\n",
                " line 4: malformed JSON at column 30: expected a quoted key, found '}'"},
        BadCase{"truncated", std::string(kRecorded) + "{\"time_ns\":17972427", " line 13: malformed JSON at column 20"},
        BadCase{"not_a_status", "{\"a\":1}\n[]\n", ": none of its 2 lines is a status (first: line 1, no numeric"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return info.param.name; });

TEST(PlotCliTest, RunDirIsRequiredAndHelpWorks) {
  EXPECT_EQ(RunDtd3("plot").status, 2);
  const Result help = RunDtd3("plot --help");
  EXPECT_EQ(help.status, 0) << help.output;
  EXPECT_NE(help.output.find("RUN_DIR"), std::string::npos) << help.output;
  EXPECT_NE(help.output.find("--out"), std::string::npos) << help.output;
}

}  // namespace
}  // namespace dtd3::testing
