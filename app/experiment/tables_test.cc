#include "app/experiment/tables.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace dtd3::app::experiment {
namespace {
namespace fs = std::filesystem;

TEST(ExperimentTablesTest, JsonValueReadsPrettyPrintedAndCompactObjects) {
  EXPECT_DOUBLE_EQ(JsonValue("{\n \"success_rate\": 0.85,\n \"x\": 1}", "success_rate", -1), 0.85);
  EXPECT_DOUBLE_EQ(JsonValue("{\"success_rate\":0.5}", "success_rate", -1), 0.5);
  EXPECT_DOUBLE_EQ(JsonValue("{\"other\": 1}", "success_rate", -1), -1);
  EXPECT_DOUBLE_EQ(JsonValue("{\"success_rate\": null}", "success_rate", -1), -1);
}

// Three seeds of one row and the MPC on one scenario: the row's mean, sd,
// range, pooled Wilson interval, the paper's number and the MPC's column.
TEST(ExperimentTablesTest, TheTableRowHoldsTheSeedsStatisticsThePaperAndTheMpc) {
  std::vector<EvalRow> rows;
  for (double s : {0.815, 0.835, 0.850}) {
    EvalRow r;
    r.cell_id = "dynamic_td3/s3d4/seed" + std::to_string(rows.size() + 1);
    r.row = "dynamic_td3";
    r.scenario = "s3d4";
    r.seed = static_cast<int>(rows.size()) + 1;
    r.episodes = 200;
    r.success = s;
    r.mean_cost = 5.0;
    r.cost_limit = 4.5;
    rows.push_back(r);
  }
  EvalRow mpc;
  mpc.cell_id = "mpc/s3d4";
  mpc.row = "mpc";
  mpc.planner = true;
  mpc.scenario = "s3d4";
  mpc.episodes = 200;
  mpc.success = 0.97;
  rows.push_back(mpc);
  const TableText t = RenderTables(1, rows, {{{"s3d4", "dynamic_td3"}, 0.71}}, "# T");
  // 500 of 600 pooled: Wilson [0.8014, 0.8610] (hand-computed as in stats_test).
  EXPECT_NE(t.table_csv.find("s3d4,dynamic_td3,3,0.833,0.018,0.815,0.850,0.801,0.861,0.000,5.00,4.50,"),
            std::string::npos)
      << t.table_csv;
  EXPECT_NE(t.table_csv.find(",0.71,0.970\n"), std::string::npos) << t.table_csv;
  EXPECT_NE(t.markdown.find("| s3d4 | dynamic_td3 | 3 | 0.833 (0.018) [0.815-0.850] |"), std::string::npos)
      << t.markdown;
  EXPECT_NE(t.cells_csv.find("dynamic_td3/s3d4/seed1,dynamic_td3,s3d4,1,200,0.815,"), std::string::npos) << t.cells_csv;
}

TEST(ExperimentTablesTest, ThePaperNumbersComeFromItsCsvFiles) {
  const std::string dir = (fs::temp_directory_path() / ("dtd3_paper_" + std::to_string(::getpid()))).string();
  fs::create_directories(dir);
  std::ofstream(dir + "/paper_results.csv") << "table,scenario,metric,DDPG,SAC,TD3,I-TD3,TD3_EE,Dynamic_TD3\n"
                                            << "I,s3d4,success_rate,0.57,0.62,0.68,0.67,0.69,0.71\n"
                                            << "I,s3d4,energy,1,2,3,4,5,6\n";
  std::ofstream(dir + "/paper_ablation.csv") << "row,safe_decision,atrem,pag_kf,flight_time_s,energy,trajectory_m,"
                                                "success_rate\nF,1,1,1,139.79,168.41,252.08,0.67\n";
  const auto one = PaperSuccess(1, dir);
  EXPECT_DOUBLE_EQ(one.at({"s3d4", "itd3"}), 0.67);
  EXPECT_DOUBLE_EQ(one.at({"s3d4", "dynamic_td3"}), 0.71);
  EXPECT_EQ(one.size(), 6u);  // success rates only
  EXPECT_DOUBLE_EQ(PaperSuccess(2, dir).at({"s3d5", "F"}), 0.67);
  EXPECT_TRUE(PaperSuccess(1, dir + "/missing").empty());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dtd3::app::experiment
