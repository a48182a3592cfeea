// The experiment's outputs (docs/EXPERIMENTS.md), from the evaluation
// reports of its finished cells:
//   cells.csv       one row per (cell, evaluation scenario), with the
//                   success rate's 95 % Wilson interval;
//   table<N>.csv    one row per (scenario, table row): mean, spread, min and
//                   max over the seeds, the seed count, the paper's number
//                   and our MPC's;
//   table<N>.md     the same as Markdown, with the command that made it.
#ifndef DTD3_APP_EXPERIMENT_TABLES_H_
#define DTD3_APP_EXPERIMENT_TABLES_H_

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "app/experiment/runner.h"

namespace dtd3::app::experiment {

struct EvalRow {
  std::string cell_id, row, scenario;
  bool planner = false;
  int seed = 0;
  int episodes = 0;
  double success = 0, collision = 0, out_of_bounds = 0, timeout = 0;
  double flight_time_s = 0, trajectory_m = 0, energy = 0, mean_cost = 0, cost_limit = 0;
};

// The number after "key" and its colon in a JSON object (spaces allowed),
// or `fallback`.
double JsonValue(const std::string& json, const std::string& key, double fallback);

// The rows of every finished cell (its `done` marker), in cell order.
// `cost_limits`: scenario name -> its cost limit.
std::vector<EvalRow> CollectRows(const std::vector<PlannedCell>& cells, const std::string& out_dir,
                                 const std::map<std::string, double>& cost_limits);

// The paper's success rates: (scenario, row) -> rate. Table 1 from
// paper_results.csv (rows named by our agent names), table 2 from
// paper_ablation.csv (rows A-F, scenario s3d5). A missing file gives none.
std::map<std::pair<std::string, std::string>, double> PaperSuccess(int table, const std::string& paper_dir);

struct TableText {
  std::string cells_csv, table_csv, markdown;
};
TableText RenderTables(int table, const std::vector<EvalRow>& rows,
                       const std::map<std::pair<std::string, std::string>, double>& paper, const std::string& header);

}  // namespace dtd3::app::experiment

#endif  // DTD3_APP_EXPERIMENT_TABLES_H_
