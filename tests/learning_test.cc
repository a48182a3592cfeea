// Learning happens through the distributed path: the default agent
// (idl/config.proto) trained by separate actor, replay and learner
// processes over DDS, judged by the same `dtd3 eval` as every other policy,
// on fixed evaluation seeds.
//
// s1d1 (one static obstacle, one hunting threat, sensor noise on), with
// every learning default (Dynamic-TD3, the set encoder, the MPC teacher)
// and 50,000 updates, in one attempt (no retry): above the potential-field
// planner on the same 100 episodes (0.76-0.77 on 200 episodes; an untrained
// policy scores 0 here, trained ones 0.89-0.90). It is the one training run
// of the suite: the easy arena's (no threats, no obstacles, noise off; it
// reached 1.000 in every run) asked less of the same path for a quarter
// of ctest's wall time, and was dropped (docs/TESTING.md).
// The test is not RUN_SERIAL: its budget is in updates and the insert
// credits hold the sample ratio, so unit tests beside it slow it down but
// do not change how much data each update gets. The set encoder costs
// 2.6-2.9x the MLP's time per update, so a launch may take up to 900 s on a
// loaded 2-core machine.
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

// `dtd3 eval` of `policy_args` (--checkpoint DIR or --policy NAME) on
// `episodes` episodes of --seed 11 of `preset`; the success rate or -1.
double Evaluate(const std::string& preset, const std::vector<std::string>& policy_args, int episodes,
                const std::string& report) {
  std::vector<std::string> cmd = {DtdBin(), "eval", "--config", SourceDir() + "/deploy/configs/" + preset + ".textproto",
                                  "--episodes", std::to_string(episodes), "--seed", "11", "--report", report};
  cmd.insert(cmd.end(), policy_args.begin(), policy_args.end());
  const int eval = RunCommand(cmd, 120);
  EXPECT_EQ(eval, 0);
  std::stringstream text;
  text << std::ifstream(report).rdbuf();
  const double success = util::JsonNumber(text.str(), "success_rate", -1);
  std::printf("%s: success_rate %.3f\n%s\n", report.c_str(), success, text.str().c_str());
  return success;
}

// Trains on `preset` with `seed` and the extra settings, evaluates the
// checkpoint on `episodes` fixed-seed episodes; the success rate or -1.
double TrainAndEvaluate(const std::string& preset, int seed, const std::vector<std::string>& settings, int episodes) {
  TestRun run("learn_" + preset + std::to_string(seed));
  std::vector<std::string> all = {"run.status_period_s=10", "agent.seed=" + std::to_string(seed),
                                  "actor.seed=" + std::to_string(1000 * seed)};
  all.insert(all.end(), settings.begin(), settings.end());
  const std::string config = run.WriteConfig(preset, all);
  const int launch = RunCommand({DtdBin(), "launch", "--actors", "2", "--config", config}, 900);
  EXPECT_EQ(launch, 0) << "see " << run.dir << "/logs";
  if (launch != 0) return -1;
  std::printf("%s, seed %d\n", preset.c_str(), seed);
  return Evaluate(preset, {"--checkpoint", run.dir + "/checkpoint"}, episodes, run.dir + "/eval.json");
}

TEST(LearningTest, TheDefaultAgentFliesPastAHuntingThreatOnS1d1BetterThanThePotentialField) {
  const double apf = Evaluate("s1d1", {"--policy", "apf"}, 100, ::testing::TempDir() + "/learning_apf_s1d1.json");
  ASSERT_GT(apf, 0.5);  // the reference itself works on these episodes
  EXPECT_GT(TrainAndEvaluate("s1d1", 1, {"run.budget_updates=50000"}, 100), apf);
}

}  // namespace
}  // namespace dtd3::testing
