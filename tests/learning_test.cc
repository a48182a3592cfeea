// Learning happens through the distributed path: TD3 trained by separate
// actor, replay and learner processes over DDS on an easy arena (no threats,
// noise off) reaches the goal in at least 80% of evaluation episodes, judged
// by the same `dtd3 eval` as every other policy.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/util/json_fields.h"
#include "tests/cluster_harness.h"

namespace dtd3::testing {
namespace {

TEST(LearningTest, Td3ReachesTheGoalThroughTheDistributedPath) {
  TestRun run("learn");
  const std::string config = run.WriteConfig("easy", {"run.budget_updates=40000", "run.status_period_s=10"});
  const int launch = RunCommand({DtdBin(), "launch", "--actors", "2", "--config", config}, 480);
  ASSERT_EQ(launch, 0) << "see " << run.dir << "/logs";

  const std::string report = run.dir + "/eval.json";
  const int eval =
      RunCommand({DtdBin(), "eval", "--config", SourceDir() + "/deploy/configs/easy.textproto", "--checkpoint",
                  run.dir + "/checkpoint", "--episodes", "100", "--seed", "11", "--report", report},
                 120);
  ASSERT_EQ(eval, 0);
  std::stringstream text;
  text << std::ifstream(report).rdbuf();
  const double success = util::JsonNumber(text.str(), "success_rate", -1);
  std::printf("evaluation of the trained policy: success_rate %.3f\n", success);
  EXPECT_GE(success, 0.8) << text.str();
}

}  // namespace
}  // namespace dtd3::testing
