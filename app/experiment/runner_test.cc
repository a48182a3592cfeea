#include "app/experiment/runner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <string>

namespace dtd3::app::experiment {
namespace {
namespace fs = std::filesystem;

std::string ValueAfter(const std::vector<std::string>& argv, const std::string& flag) {
  const auto it = std::find(argv.begin(), argv.end(), flag);
  return it == argv.end() || it + 1 == argv.end() ? "" : *(it + 1);
}

// Stands in for `dtd3`: a launch writes a checkpoint manifest with the
// updates its script says (the budget by default), an eval writes a report.
class FakeDtd3 : public Executor {
 public:
  struct Launch {
    int rc = 0;
    int64_t updates = 100;
    bool stop = false;  // the user interrupts during this launch
  };
  std::deque<Launch> launches;  // scripted, in call order; then defaults
  std::vector<std::vector<std::string>> calls;
  bool* stop_flag = nullptr;

  int Run(const std::vector<std::string>& argv, const std::string&, const std::function<void()>& tick) override {
    calls.push_back(argv);
    if (tick) tick();
    if (argv[1] == "launch") {
      Launch l;
      if (!launches.empty()) {
        l = launches.front();
        launches.pop_front();
      }
      const std::string ckpt = ValueAfter(argv, "--run-dir") + "/checkpoint";
      fs::create_directories(ckpt);
      std::ofstream(ckpt + "/manifest.txt") << "format dtd3-checkpoint-v1\nkind TD3\nupdates " << l.updates << "\n";
      if (l.stop) *stop_flag = true;
      return l.rc;
    }
    std::ofstream(ValueAfter(argv, "--report")) << "{\n \"episodes\": 10,\n \"success_rate\": 0.7\n}\n";
    return 0;
  }
  int Launches() const {
    return static_cast<int>(std::count_if(calls.begin(), calls.end(), [](const auto& a) { return a[1] == "launch"; }));
  }
};

class ExperimentRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    out_ = (fs::temp_directory_path() / ("dtd3_exp_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    fs::remove_all(out_);
    Spec spec;
    spec.seeds = 2;
    spec.agents = {"td3"};
    spec.planners = {"apf"};
    spec.scenarios = {"s1d1"};
    for (const auto& c : BuildCells(spec)) cells_.push_back({c, c.planner ? 0 : 100});
    options_.dtd3 = "/bin/dtd3";
    options_.out_dir = out_;
    options_.stop_requested = [this] { return stop_; };
    fake_.stop_flag = &stop_;
  }
  void TearDown() override { fs::remove_all(out_); }

  std::string out_;
  std::vector<PlannedCell> cells_;  // apf/s1d1, td3/s1d1/seed1, td3/s1d1/seed2
  RunnerOptions options_;
  FakeDtd3 fake_;
  bool stop_ = false;
};

TEST_F(ExperimentRunnerTest, RunsEveryCellAndARerunSkipsThemAll) {
  const RunSummary first = RunCells(cells_, options_, &fake_);
  EXPECT_EQ(first.done, 3);
  EXPECT_EQ(first.skipped, 0);
  EXPECT_TRUE(first.failed.empty());
  EXPECT_EQ(fake_.Launches(), 2);
  EXPECT_EQ(fake_.calls.size(), 2u + 3u);  // two launches, three evals
  // The planner is evaluated by name, a policy from its own checkpoint.
  EXPECT_EQ(ValueAfter(fake_.calls[0], "--policy"), "apf");
  const auto& launch = fake_.calls[1];
  EXPECT_EQ(ValueAfter(launch, "--run-dir"), out_ + "/cells/td3/s1d1/seed1/run");
  EXPECT_NE(std::find(launch.begin(), launch.end(), "agent.seed=1"), launch.end());
  EXPECT_NE(std::find(launch.begin(), launch.end(), "actor.seed=1000"), launch.end());
  EXPECT_NE(std::find(launch.begin(), launch.end(), "transport.run_namespace=" + CellNamespace(out_, "td3/s1d1/seed1")),
            launch.end());
  EXPECT_EQ(ValueAfter(fake_.calls[2], "--checkpoint"), out_ + "/cells/td3/s1d1/seed1/run/checkpoint");

  fake_.calls.clear();
  const RunSummary second = RunCells(cells_, options_, &fake_);
  EXPECT_EQ(second.done, 3);
  EXPECT_EQ(second.skipped, 3);
  EXPECT_TRUE(fake_.calls.empty()) << "finished cells run nothing again";
}

TEST_F(ExperimentRunnerTest, AFailedLaunchIsRetriedOnceThenReportedAndTheRestCompletes) {
  fake_.launches = {{1, 5, false},
                    {0, 100, false},  // seed 1: fails, the retry finishes
                    {1, 5, false},
                    {2, 5, false}};  // seed 2: fails twice
  const RunSummary s = RunCells(cells_, options_, &fake_);
  EXPECT_EQ(fake_.Launches(), 4);
  EXPECT_EQ(s.done, 2);
  ASSERT_EQ(s.failed.size(), 1u);
  EXPECT_NE(s.failed[0].find("td3/s1d1/seed2: launch exited with status 2 at 5 updates of 100"), std::string::npos)
      << s.failed[0];
  EXPECT_TRUE(fs::exists(out_ + "/cells/td3/s1d1/seed2/failed"));
  EXPECT_FALSE(fs::exists(out_ + "/cells/td3/s1d1/seed2/done"));
  // A run that exits 0 short of its budget is not finished either.
  fake_.calls.clear();
  fake_.launches = {{0, 60, false}, {0, 100, false}};
  const RunSummary again = RunCells(cells_, options_, &fake_);
  EXPECT_EQ(again.done, 3);
  EXPECT_EQ(again.skipped, 2);
  EXPECT_EQ(fake_.Launches(), 2);
  EXPECT_FALSE(fs::exists(out_ + "/cells/td3/s1d1/seed2/failed"));
}

TEST_F(ExperimentRunnerTest, AnInterruptedCellIsRelaunchedInItsOwnRunDirectory) {
  fake_.launches = {{0, 40, true}};  // seed 1 stopped at 40 of 100 updates
  const RunSummary s = RunCells(cells_, options_, &fake_);
  EXPECT_TRUE(s.interrupted);
  EXPECT_EQ(s.done, 1);  // the planner
  EXPECT_FALSE(fs::exists(out_ + "/cells/td3/s1d1/seed1/done"));
  EXPECT_FALSE(fs::exists(out_ + "/cells/td3/s1d1/seed1/failed"));
  EXPECT_EQ(CheckpointUpdates(out_ + "/cells/td3/s1d1/seed1/run/checkpoint"), 40);

  stop_ = false;
  fake_.calls.clear();
  const RunSummary resumed = RunCells(cells_, options_, &fake_);
  EXPECT_FALSE(resumed.interrupted);
  EXPECT_EQ(resumed.done, 3);
  EXPECT_EQ(resumed.skipped, 1);
  ASSERT_FALSE(fake_.calls.empty());
  EXPECT_EQ(fake_.calls[0][1], "launch");
  EXPECT_EQ(ValueAfter(fake_.calls[0], "--run-dir"), out_ + "/cells/td3/s1d1/seed1/run");  // resumes there
}

TEST_F(ExperimentRunnerTest, ACellInterruptedAfterItsBudgetIsEvaluatedWithoutAnotherLaunch) {
  fake_.launches = {{0, 100, true}};  // stopped at the very end of seed 1
  EXPECT_TRUE(RunCells(cells_, options_, &fake_).interrupted);
  stop_ = false;
  fake_.calls.clear();
  const RunSummary s = RunCells(cells_, options_, &fake_);
  EXPECT_EQ(s.done, 3);
  ASSERT_FALSE(fake_.calls.empty());
  EXPECT_EQ(fake_.calls[0][1], "eval") << "seed 1 holds its budget: evaluated, not trained again";
  EXPECT_EQ(fake_.Launches(), 1);  // seed 2 only
}

TEST_F(ExperimentRunnerTest, AFinishedCellGivenAnotherEvaluationScenarioIsEvaluatedThereAndNotTrainedAgain) {
  ASSERT_EQ(RunCells(cells_, options_, &fake_).done, 3);
  // The same cells trained on s1d1 and now evaluated on s3d4 too (--train-on
  // s1d1 over a per-scenario experiment), with a time budget: nothing in the
  // checkpoint says the budget was reached, the done file does.
  Spec spec;
  spec.scenarios = {"s3d4"};
  const Scenario s3d4 = BuildCells(spec)[0].eval_scenarios[0];
  for (auto& p : cells_) {
    p.cell.eval_scenarios.push_back(s3d4);
    p.budget_updates = 0;
  }
  fake_.calls.clear();
  const RunSummary s = RunCells(cells_, options_, &fake_);
  EXPECT_EQ(s.done, 3);
  EXPECT_EQ(s.skipped, 0);
  EXPECT_EQ(s.reevaluated, 3);
  EXPECT_EQ(fake_.Launches(), 0);
  ASSERT_EQ(fake_.calls.size(), 3u);  // one eval per cell, on s3d4 only
  for (const auto& call : fake_.calls) {
    EXPECT_EQ(call[1], "eval");
    const std::string report = ValueAfter(call, "--report");
    EXPECT_EQ(report.substr(report.size() - 10), "/s3d4.json") << report;
  }
  fake_.calls.clear();
  const RunSummary again = RunCells(cells_, options_, &fake_);
  EXPECT_EQ(again.skipped, 3);
  EXPECT_EQ(again.reevaluated, 0);
  EXPECT_TRUE(fake_.calls.empty());
}

TEST(ExperimentRunnerHelpersTest, CellDomainsAndNamespacesDifferAcrossCellsAndExperiments) {
  EXPECT_NE(CellNamespace("/a", "td3/s1d1/seed1"), CellNamespace("/a", "td3/s1d1/seed2"));
  EXPECT_NE(CellNamespace("/a", "td3/s1d1/seed1"), CellNamespace("/b", "td3/s1d1/seed1"));
  for (const char* id : {"x", "y", "z"}) {
    EXPECT_GE(CellDomain("/a", id), 100);
    EXPECT_LE(CellDomain("/a", id), 199);
  }
}

TEST(ExperimentRunnerHelpersTest, LatestLearnerUpdatesReadsTheLastLearnerLine) {
  const std::string path = (fs::temp_directory_path() / ("dtd3_metrics_" + std::to_string(::getpid()))).string();
  EXPECT_EQ(LatestLearnerUpdates(path), -1);
  std::ofstream(path) << "{\"role\":\"learner\",\"status\":{\"updates\":10}}\n"
                      << "{\"role\":\"actor\",\"status\":{\"env_steps\":99}}\n"
                      << "{\"role\":\"learner\",\"status\":{\"updates\":1234,\"x\":1}}\n"
                      << "{\"role\":\"replay\",\"status\":{\"updates\":7}}\n";
  EXPECT_EQ(LatestLearnerUpdates(path), 1234);
  fs::remove(path);
}

}  // namespace
}  // namespace dtd3::app::experiment
