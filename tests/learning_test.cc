// Learning happens through the distributed path: TD3 trained by separate
// actor, replay and learner processes over DDS, judged by the same
// `dtd3 eval` as every other policy, on fixed evaluation seeds.
//
// - easy arena (no threats, no obstacles, noise off): at least 80% success
//   after 40,000 updates, in one attempt (no retry).
// - s1d1 (one static obstacle, one hunting threat, sensor noise on), with
//   every learning default of idl/config.proto and 50,000 updates (about
//   3 minutes on two cores): at least 50% success. An untrained policy scores 0 here; the potential-
//   field planner 76.5% (runs of 8 minutes and more reach it: README).
// Every attempt's report is printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/util/json_fields.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

// Trains on `preset` with `seed` and the extra settings, evaluates the
// checkpoint on `episodes` fixed-seed episodes; the success rate or -1.
double TrainAndEvaluate(const std::string& preset, int seed, const std::vector<std::string>& settings, int episodes) {
  TestRun run("learn_" + preset + std::to_string(seed));
  std::vector<std::string> all = {"run.status_period_s=10", "agent.seed=" + std::to_string(seed),
                                  "actor.seed=" + std::to_string(1000 * seed)};
  all.insert(all.end(), settings.begin(), settings.end());
  const std::string config = run.WriteConfig(preset, all);
  const int launch = RunCommand({DtdBin(), "launch", "--actors", "2", "--config", config}, 480);
  EXPECT_EQ(launch, 0) << "see " << run.dir << "/logs";
  if (launch != 0) return -1;
  const std::string report = run.dir + "/eval.json";
  const int eval = RunCommand(
      {DtdBin(), "eval", "--config", SourceDir() + "/deploy/configs/" + preset + ".textproto", "--checkpoint",
       run.dir + "/checkpoint", "--episodes", std::to_string(episodes), "--seed", "11", "--report", report},
      120);
  EXPECT_EQ(eval, 0);
  std::stringstream text;
  text << std::ifstream(report).rdbuf();
  const double success = util::JsonNumber(text.str(), "success_rate", -1);
  std::printf("%s, seed %d: success_rate %.3f\n%s\n", preset.c_str(), seed, success, text.str().c_str());
  return success;
}

TEST(LearningTest, Td3ReachesTheGoalThroughTheDistributedPath) { EXPECT_GE(TrainAndEvaluate("easy", 1, {}, 100), 0.8); }

TEST(LearningTest, Td3LearnsToFlyPastAHuntingThreatOnS1d1) {
  EXPECT_GE(TrainAndEvaluate("s1d1", 1, {"run.budget_updates=50000"}, 100), 0.5);
}

}  // namespace
}  // namespace dtd3::testing
