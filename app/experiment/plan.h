// The cells of `dtd3 experiment` (docs/EXPERIMENTS.md): which runs make the
// paper's Table I (agents x scenarios, and the two planners) and Table II
// (the ablation rows A-F), each with the settings that define it.
// Transport-free and process-free: the runner (runner.h) executes them.
#ifndef DTD3_APP_EXPERIMENT_PLAN_H_
#define DTD3_APP_EXPERIMENT_PLAN_H_

#include <cstdint>
#include <string>
#include <vector>

namespace dtd3::app::experiment {

struct Spec {
  int table = 1;                       // 1 or 2
  int seeds = 3;                       // training seeds 1..seeds
  std::vector<std::string> agents;     // Table I rows (empty: all six); Table II: ignored
  std::vector<std::string> scenarios;  // evaluation scenarios (empty: the table's own)
  std::vector<std::string> planners;   // planner rows of either table (empty: apf, mpc); "none" for none
  int64_t budget_updates = 0;          // 0: the config's run.budget_updates
  double budget_seconds = 0;           // 0: no time budget
  // "per-scenario": one run per evaluation scenario, evaluated there; or a
  // scenario name ("mixture", "s3d5", ...): one run trained on it per row
  // and seed, evaluated on every evaluation scenario.
  std::string train_on = "per-scenario";
  int eval_episodes = 200;
  uint64_t eval_seed = 1;  // the planners' and every policy's episodes; training seeds are N000
  std::string config_dir = "deploy/configs";
  std::vector<std::string> overrides;  // --set path=value, for every training cell
};

// A scenario the tables evaluate on: a config file plus settings (the
// noisier s3d5 variant is s3d5 with stronger sensor noise).
struct Scenario {
  std::string name;
  std::string config;                 // path of its .textproto
  std::vector<std::string> settings;  // --set path=value on top of the file
};

struct Cell {
  std::string id;   // unique, a relative path: "dynamic_td3/s3d5/seed1", "mpc/s3d5", "F/s3d5_noisy/seed2"
  std::string row;  // the table row: agent name, planner name or ablation letter
  bool planner = false;
  int seed = 0;                          // training seed (0 for a planner)
  Scenario train;                        // what a training cell trains on (config "" for a planner)
  std::vector<std::string> settings;     // --set lines of the training run, after train.settings
  std::vector<Scenario> eval_scenarios;  // each evaluated on Spec::eval_episodes episodes
};

// Table I's agent names (in the paper's column order) and planner names.
const std::vector<std::string>& AgentNames();    // ddpg, sac, td3, itd3, td3_ee, dynamic_td3
const std::vector<std::string>& PlannerNames();  // apf, mpc
// The scenarios a name may denote: s1d1 .. s3d5, mixture (training only)
// and s3d5_noisy. Throws std::invalid_argument for another name.
Scenario ScenarioNamed(const std::string& name, const std::string& config_dir);

// The settings of Table II's row "A".."F" (safe decision, ATREM, PAG-KF as
// in the paper's Table II).
std::vector<std::string> AblationSettings(const std::string& row);

// Every cell of `spec` in run order (planners first: they are quick).
// Throws std::invalid_argument naming the argument for an unknown agent,
// planner, scenario or training scenario, a table other than 1 or 2,
// seeds < 1, episodes < 1, or a negative budget.
std::vector<Cell> BuildCells(const Spec& spec);

}  // namespace dtd3::app::experiment

#endif  // DTD3_APP_EXPERIMENT_PLAN_H_
