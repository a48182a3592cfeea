// Learning happens through the distributed path: TD3 trained by separate
// actor, replay and learner processes over DDS on an easy arena (no threats,
// no obstacles, noise off) reaches the goal in at least 80% of evaluation
// episodes, judged by the same `dtd3 eval` as every other policy.
//
// Asynchronous training is not reproducible (which actor's data the learner
// sees when depends on timing), and TD3 occasionally collapses within the
// budget (measured: 1 run in about 7 went to 0% while the others reached
// 72-100%). So a second, independently seeded run is allowed; the test
// fails only if both miss the mark. Every attempt's result is printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/util/json_fields.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

// Trains with `seed`, evaluates the checkpoint; the success rate or -1.
double TrainAndEvaluate(int seed) {
  TestRun run("learn" + std::to_string(seed));
  const std::string config =
      run.WriteConfig("easy", {"run.budget_updates=40000", "run.status_period_s=10",
                               "agent.seed=" + std::to_string(seed), "actor.seed=" + std::to_string(1000 * seed)});
  const int launch = RunCommand({DtdBin(), "launch", "--actors", "2", "--config", config}, 480);
  EXPECT_EQ(launch, 0) << "see " << run.dir << "/logs";
  if (launch != 0) return -1;
  const std::string report = run.dir + "/eval.json";
  const int eval =
      RunCommand({DtdBin(), "eval", "--config", SourceDir() + "/deploy/configs/easy.textproto", "--checkpoint",
                  run.dir + "/checkpoint", "--episodes", "100", "--seed", "11", "--report", report},
                 120);
  EXPECT_EQ(eval, 0);
  std::stringstream text;
  text << std::ifstream(report).rdbuf();
  const double success = util::JsonNumber(text.str(), "success_rate", -1);
  std::printf("attempt with seed %d: success_rate %.3f\n%s\n", seed, success, text.str().c_str());
  return success;
}

TEST(LearningTest, Td3ReachesTheGoalThroughTheDistributedPath) {
  double best = -1;
  for (int seed : {1, 2}) {
    best = std::max(best, TrainAndEvaluate(seed));
    if (best >= 0.8) break;
  }
  EXPECT_GE(best, 0.8);
}

}  // namespace
}  // namespace dtd3::testing
