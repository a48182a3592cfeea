#include "app/experiment/plan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <stdexcept>
#include <string>

namespace dtd3::app::experiment {
namespace {

bool Has(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::string ErrorOf(const Spec& spec) {
  try {
    BuildCells(spec);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ExperimentPlanTest, TableOneIsEveryAgentOnEveryScenarioPerSeedPlusThePlanners) {
  Spec spec;
  spec.seeds = 3;
  const std::vector<Cell> cells = BuildCells(spec);
  EXPECT_EQ(cells.size(), 2u * 5 + 6u * 5 * 3);
  std::set<std::string> ids;
  for (const auto& c : cells) ids.insert(c.id);
  EXPECT_EQ(ids.size(), cells.size()) << "cell ids are unique";
  // Planners first, each evaluated once per scenario without training.
  EXPECT_TRUE(cells.front().planner);
  EXPECT_EQ(cells.front().id, "apf/s1d1");
  const auto it = std::find_if(cells.begin(), cells.end(), [](const Cell& c) { return c.id == "sac/s3d4/seed2"; });
  ASSERT_NE(it, cells.end());
  EXPECT_EQ(it->seed, 2);
  EXPECT_EQ(it->train.config, "deploy/configs/s3d4.textproto");
  EXPECT_TRUE(Has(it->settings, "agent.kind=SAC"));
  ASSERT_EQ(it->eval_scenarios.size(), 1u);
  EXPECT_EQ(it->eval_scenarios[0].name, "s3d4");
}

TEST(ExperimentPlanTest, MixtureTrainingIsOneRunPerAgentAndSeedEvaluatedEverywhere) {
  Spec spec;
  spec.seeds = 2;
  spec.train_on = "mixture";
  spec.agents = {"td3", "dynamic_td3"};
  spec.planners = {"none"};
  spec.budget_updates = 5000;
  const std::vector<Cell> cells = BuildCells(spec);
  ASSERT_EQ(cells.size(), 4u);
  EXPECT_EQ(cells[0].id, "td3/mixture/seed1");
  EXPECT_EQ(cells[0].train.config, "deploy/configs/mixture.textproto");
  EXPECT_EQ(cells[0].eval_scenarios.size(), 5u);
  EXPECT_TRUE(Has(cells[0].settings, "run.budget_updates=5000"));
  EXPECT_TRUE(Has(cells[3].settings, "agent.kind=DYNAMIC_TD3"));
}

TEST(ExperimentPlanTest, TableTwoIsTheSixAblationRowsOnS3d5AndItsNoisierVariant) {
  Spec spec;
  spec.table = 2;
  spec.seeds = 1;
  spec.overrides = {"agent.hidden=64"};
  spec.planners = {"none"};
  const std::vector<Cell> cells = BuildCells(spec);
  ASSERT_EQ(cells.size(), 6u * 2);
  for (const auto& c : cells) EXPECT_FALSE(c.planner);
  EXPECT_EQ(cells[0].id, "A/s3d5/seed1");
  EXPECT_EQ(cells[1].id, "A/s3d5_noisy/seed1");
  EXPECT_FALSE(cells[1].train.settings.empty()) << "the noisy variant carries its sensor settings";
  EXPECT_EQ(AblationSettings("A"),
            (std::vector<std::string>{"agent.kind=TD3", "perception.atrem=false", "perception.pag_kf=false"}));
  EXPECT_EQ(AblationSettings("D"),
            (std::vector<std::string>{"agent.kind=DYNAMIC_TD3", "perception.atrem=true", "perception.pag_kf=false"}));
  EXPECT_EQ(AblationSettings("F"),
            (std::vector<std::string>{"agent.kind=DYNAMIC_TD3", "perception.atrem=true", "perception.pag_kf=true"}));
  EXPECT_TRUE(Has(cells.back().settings, "agent.hidden=64"));
}

TEST(ExperimentPlanTest, TableTwoTrainedOnS3d5IsOneRunPerRowAndSeedEvaluatedOnBothVariants) {
  Spec spec;
  spec.table = 2;
  spec.seeds = 3;
  spec.train_on = "s3d5";
  const std::vector<Cell> cells = BuildCells(spec);
  ASSERT_EQ(cells.size(), 2u * 2 + 6u * 3);  // the planners on both variants, and the paper's 18 runs
  EXPECT_EQ(cells[0].id, "apf/s3d5");
  EXPECT_EQ(cells[3].id, "mpc/s3d5_noisy");
  EXPECT_EQ(cells[4].id, "A/s3d5/seed1");  // the per-scenario s3d5 cell's id: its run is reused
  EXPECT_EQ(cells.back().id, "F/s3d5/seed3");
  for (const auto& c : cells) {
    if (c.planner) continue;
    EXPECT_EQ(c.train.config, "deploy/configs/s3d5.textproto");
    EXPECT_TRUE(c.train.settings.empty()) << "trained on s3d5 itself, not the noisy variant";
    ASSERT_EQ(c.eval_scenarios.size(), 2u);
    EXPECT_EQ(c.eval_scenarios[0].name, "s3d5");
    EXPECT_EQ(c.eval_scenarios[1].name, "s3d5_noisy");
  }
}

TEST(ExperimentPlanTest, BadArgumentsAreRefusedByName) {
  Spec spec;
  spec.agents = {"ppo"};
  EXPECT_NE(ErrorOf(spec).find("--agents: 'ppo' is not one of ddpg, sac, td3"), std::string::npos) << ErrorOf(spec);
  spec = Spec();
  spec.scenarios = {"s9d9"};
  EXPECT_NE(ErrorOf(spec).find("--scenarios: 's9d9'"), std::string::npos) << ErrorOf(spec);
  spec = Spec();
  spec.seeds = 0;
  EXPECT_NE(ErrorOf(spec).find("--seeds: 0 must be >= 1"), std::string::npos) << ErrorOf(spec);
  spec = Spec();
  spec.table = 3;
  EXPECT_NE(ErrorOf(spec).find("--table: 3 must be 1 or 2"), std::string::npos) << ErrorOf(spec);
  spec = Spec();
  spec.planners = {"rrt"};
  EXPECT_NE(ErrorOf(spec).find("--planners: 'rrt'"), std::string::npos) << ErrorOf(spec);
  spec = Spec();
  spec.budget_updates = 10;
  spec.budget_seconds = 5;
  EXPECT_NE(ErrorOf(spec).find("give one of them"), std::string::npos) << ErrorOf(spec);
  spec = Spec();
  spec.train_on = "s9d9";
  EXPECT_NE(ErrorOf(spec).find("--train-on: 's9d9' is not per-scenario, mixture or one of"), std::string::npos)
      << ErrorOf(spec);
  EXPECT_THROW(AblationSettings("G"), std::invalid_argument);
}

}  // namespace
}  // namespace dtd3::app::experiment
