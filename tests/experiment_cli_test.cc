// `dtd3 experiment` end to end on tiny tables (one agent, one planner, one
// scenario, a few hundred updates per cell): the tables are made, a rerun
// skips the finished cells, an interrupted cell resumes from its
// checkpoint, and bad arguments exit 2 naming the argument.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/experiment/runner.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {
namespace fs = std::filesystem;

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A tiny Table I into `out`: td3 on s1d1 (and the potential field unless
// `planners` says otherwise), the fast service settings.
std::vector<std::string> TinyExperiment(const std::string& out, int seeds, int budget, const std::string& planners) {
  std::vector<std::string> argv = {DtdBin(),
                                   "experiment",
                                   "--table",
                                   "1",
                                   "--out",
                                   out,
                                   "--agents",
                                   "td3",
                                   "--planners",
                                   planners,
                                   "--scenarios",
                                   "s1d1",
                                   "--seeds",
                                   std::to_string(seeds),
                                   "--budget-updates",
                                   std::to_string(budget),
                                   "--episodes",
                                   "5",
                                   "--config-dir",
                                   SourceDir() + "/deploy/configs",
                                   "--paper-dir",
                                   SourceDir() + "/docs/paper"};
  for (const auto& s : FastClusterSettings()) argv.insert(argv.end(), {"--set", s});
  argv.insert(argv.end(), {"--set", "learner.checkpoint_every_s=1"});
  return argv;
}

class ExperimentCliTest : public ClusterFixture<> {};

TEST_F(ExperimentCliTest, ATinyTableIsMadeAndARerunSkipsItsCells) {
  TestRun run("experiment_tiny");
  const std::string out = run.dir + "/ex";
  // 1,500 updates a cell: each seed then has learner points over most of its run, so the seeds' curves
  // overlap and the band has points (at 300 a seed could have one point, after the other's last).
  ASSERT_EQ(RunCommand(TinyExperiment(out, 2, 1500, "apf"), 240), 0) << "see " << out;
  const std::string table = Read(out + "/table1.md");
  EXPECT_NE(table.find("| s1d1 | td3 | 2 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| s1d1 | apf | 1 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| 0.90 |"), std::string::npos) << "the paper's TD3 on s1d1 beside ours\n" << table;
  const std::string cells = Read(out + "/cells.csv");
  EXPECT_EQ(std::count(cells.begin(), cells.end(), '\n'), 4) << cells;  // header + 3 cells
  EXPECT_NE(Read(out + "/table1.csv").find("s1d1,td3,2,"), std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/curves_s1d1.png")) << "the learning curves with their band over seeds";
  for (int e = 0; e < 3; ++e) {  // the same evaluation episodes, every row side by side
    EXPECT_TRUE(fs::exists(out + "/episodes_s1d1_" + std::to_string(e) + ".png")) << e;
  }
  EXPECT_TRUE(fs::exists(out + "/cells/td3/s1d1/seed1/pictures_s1d1/episode_0002.png"));
  EXPECT_TRUE(fs::exists(out + "/cells/apf/s1d1/pictures_s1d1/episode_0000.png"));
  EXPECT_FALSE(fs::exists(out + "/cells/td3/s1d1/seed2/pictures_s1d1")) << "a row is drawn by its lowest seed";
  EXPECT_NE(Read(out + "/curves.csv").find("s1d1,td3,2,"), std::string::npos) << Read(out + "/curves.csv");

  const std::string report = out + "/cells/td3/s1d1/seed1/eval/s1d1.json";
  const auto before = fs::last_write_time(report);
  const auto log_size = fs::file_size(out + "/cells/td3/s1d1/seed1/launch.log");
  ASSERT_EQ(RunCommand(TinyExperiment(out, 2, 1500, "apf"), 60), 0);
  EXPECT_EQ(fs::last_write_time(report), before) << "a finished cell is not evaluated again";
  EXPECT_EQ(fs::file_size(out + "/cells/td3/s1d1/seed1/launch.log"), log_size) << "nor trained again";
  EXPECT_EQ(Read(out + "/table1.md"), table);
}

TEST_F(ExperimentCliTest, AnInterruptedCellResumesFromItsCheckpoint) {
  TestRun run("experiment_resume");
  const std::string out = run.dir + "/ex";
  const std::string cell = out + "/cells/td3/s1d1/seed1";
  const int i = sup_.Start("experiment", true, TinyExperiment(out, 1, 6000, "none"));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (app::experiment::CheckpointUpdates(cell + "/run/checkpoint") < 300 &&
         std::chrono::steady_clock::now() < deadline) {
    sup_.Poll();
    ASSERT_TRUE(sup_.children()[i].running) << "the experiment ended before it was interrupted";
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ASSERT_GE(app::experiment::CheckpointUpdates(cell + "/run/checkpoint"), 300);
  kill(sup_.children()[i].pid, SIGINT);
  const auto stop_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (sup_.children()[i].running && std::chrono::steady_clock::now() < stop_deadline) {
    sup_.Poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_FALSE(sup_.children()[i].running) << "SIGINT did not stop the experiment within 60 s";
  EXPECT_EQ(sup_.children()[i].exit_code, 1) << "an interrupted experiment is not a success";
  EXPECT_FALSE(fs::exists(cell + "/done"));
  const int64_t stopped_at = app::experiment::CheckpointUpdates(cell + "/run/checkpoint");
  EXPECT_GE(stopped_at, 300);
  EXPECT_LT(stopped_at, 6000);

  ASSERT_EQ(RunCommand(TinyExperiment(out, 1, 6000, "none"), 300), 0) << "see " << cell;
  EXPECT_TRUE(fs::exists(cell + "/done"));
  EXPECT_EQ(app::experiment::CheckpointUpdates(cell + "/run/checkpoint"), 6000);
  EXPECT_NE(Read(cell + "/run/logs/learner-0.log").find("learner: resumed from"), std::string::npos)
      << "the second launch continued the first one's checkpoint";
}

TEST(ExperimentCliArgsTest, BadArgumentsExitTwoNamingTheArgument) {
  const std::string out = ::testing::TempDir() + "/dtd3_experiment_bad";
  for (const auto& [args, message] :
       std::vector<std::pair<std::string, std::string>>{{"--agents ppo", "--agents: 'ppo' is not one of"},
                                                        {"--scenarios s9d9", "--scenarios: 's9d9'"},
                                                        {"--seeds 0", "--seeds: 0 must be >= 1"},
                                                        {"--train-on both", "--train-on: 'both'"},
                                                        {"--set agent.hidden=-3", "agent.hidden"}}) {
    const Result r =
        RunDtd3("experiment --table 1 --out " + out + " --config-dir " + SourceDir() + "/deploy/configs " + args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(out + "/cells")) << "nothing runs on bad input";

  const Result dry = RunDtd3("experiment --table 1 --out " + out + " --config-dir " + SourceDir() +
                             "/deploy/configs --agents td3 --planners apf --scenarios s1d1 --seeds 2 --dry-run");
  EXPECT_EQ(dry.status, 0) << dry.output;
  EXPECT_NE(dry.output.find("td3/s1d1/seed2: "), std::string::npos) << dry.output;
  EXPECT_NE(dry.output.find("3 cells; every configuration is valid"), std::string::npos) << dry.output;
  EXPECT_FALSE(fs::exists(out)) << "a dry run writes nothing";
}

}  // namespace
}  // namespace dtd3::testing
