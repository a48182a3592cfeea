// plan.h: the cells of Tables I and II.
#include "app/experiment/plan.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <optional>
#include <stdexcept>
#include <utility>

namespace dtd3::app::experiment {
namespace {

const std::vector<std::string>& PaperScenarios() {
  static const std::vector<std::string> names = {"s1d1", "s3d2", "s3d3", "s3d4", "s3d5"};
  return names;
}

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string Joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string KindOf(const std::string& agent) {
  std::string kind = agent;
  std::transform(kind.begin(), kind.end(), kind.begin(), [](unsigned char c) { return std::toupper(c); });
  return kind;  // the names are the lower-case agent.kind values
}

}  // namespace

const std::vector<std::string>& AgentNames() {
  static const std::vector<std::string> names = {"ddpg", "sac", "td3", "itd3", "td3_ee", "dynamic_td3"};
  return names;
}

const std::vector<std::string>& PlannerNames() {
  static const std::vector<std::string> names = {"apf", "mpc"};
  return names;
}

Scenario ScenarioNamed(const std::string& name, const std::string& config_dir) {
  if (Contains(PaperScenarios(), name) || name == "mixture") return {name, config_dir + "/" + name + ".textproto", {}};
  if (name == "s3d5_noisy") {
    // s3d5 with three times the outliers, twice as many storms, and
    // stormier storms: the variant where a filter should matter most.
    return {name,
            config_dir + "/s3d5.textproto",
            {"env.sensor.outlier_prob=0.09", "env.sensor.p_calm_to_storm=0.04", "env.sensor.storm_std_m=3"}};
  }
  throw std::invalid_argument("--scenarios: '" + name + "' is not one of " + Joined(PaperScenarios()) +
                              ", s3d5_noisy (and mixture for training)");
}

std::vector<std::string> AblationSettings(const std::string& row) {
  // Safe decision (DYNAMIC_TD3 against TD3), ATREM, PAG-KF.
  static const std::vector<std::pair<std::string, std::array<bool, 3>>> rows = {
      {"A", {false, false, false}}, {"B", {false, true, true}}, {"C", {true, false, false}},
      {"D", {true, true, false}},   {"E", {true, false, true}}, {"F", {true, true, true}}};
  for (const auto& [name, parts] : rows) {
    if (name != row) continue;
    return {std::string("agent.kind=") + (parts[0] ? "DYNAMIC_TD3" : "TD3"),
            std::string("perception.atrem=") + (parts[1] ? "true" : "false"),
            std::string("perception.pag_kf=") + (parts[2] ? "true" : "false")};
  }
  throw std::invalid_argument("ablation row '" + row + "' is not one of A, B, C, D, E, F");
}

std::vector<Cell> BuildCells(const Spec& spec) {
  if (spec.table != 1 && spec.table != 2) {
    throw std::invalid_argument("--table: " + std::to_string(spec.table) + " must be 1 or 2");
  }
  if (spec.seeds < 1) throw std::invalid_argument("--seeds: " + std::to_string(spec.seeds) + " must be >= 1");
  if (spec.eval_episodes < 1) {
    throw std::invalid_argument("--episodes: " + std::to_string(spec.eval_episodes) + " must be >= 1");
  }
  if (spec.budget_updates < 0) {
    throw std::invalid_argument("--budget-updates: " + std::to_string(spec.budget_updates) + " must be >= 0");
  }
  if (spec.budget_seconds < 0) {
    throw std::invalid_argument("--budget-seconds: " + std::to_string(spec.budget_seconds) + " must be >= 0");
  }
  std::vector<std::string> scenario_names = spec.scenarios;
  if (scenario_names.empty()) {
    scenario_names = spec.table == 1 ? PaperScenarios() : std::vector<std::string>{"s3d5", "s3d5_noisy"};
  }
  std::vector<Scenario> scenarios;
  for (const auto& name : scenario_names) {
    if (name == "mixture") throw std::invalid_argument("--scenarios: 'mixture' trains, it is not evaluated on");
    scenarios.push_back(ScenarioNamed(name, spec.config_dir));
  }
  std::vector<std::string> budget;
  if (spec.budget_updates > 0) budget.push_back("run.budget_updates=" + std::to_string(spec.budget_updates));
  if (spec.budget_updates > 0 && spec.budget_seconds > 0) {
    throw std::invalid_argument("--budget-updates and --budget-seconds: give one of them");
  }
  if (spec.budget_seconds > 0) {
    // A time budget alone: the config's update budget no longer applies.
    budget = {"run.budget_updates=0", "run.budget_seconds=" + std::to_string(spec.budget_seconds)};
  }

  // One training scenario for every cell, or none (per-scenario).
  std::optional<Scenario> train_on;
  if (spec.train_on != "per-scenario") {
    try {
      train_on = ScenarioNamed(spec.train_on, spec.config_dir);
    } catch (const std::invalid_argument&) {
      throw std::invalid_argument("--train-on: '" + spec.train_on + "' is not per-scenario, mixture or one of " +
                                  Joined(PaperScenarios()) + ", s3d5_noisy");
    }
  }

  std::vector<Cell> cells;
  std::vector<std::pair<std::string, std::vector<std::string>>> rows;  // row -> its settings
  // The planners are rows of both tables (Table II's "our MPC" column).
  std::vector<std::string> planners = spec.planners.empty() ? PlannerNames() : spec.planners;
  if (planners == std::vector<std::string>{"none"}) planners.clear();
  for (const auto& p : planners) {
    if (!Contains(PlannerNames(), p)) {
      throw std::invalid_argument("--planners: '" + p + "' is not one of " + Joined(PlannerNames()) + ", none");
    }
    for (const auto& s : scenarios) cells.push_back({p + "/" + s.name, p, true, 0, {}, {}, {s}});
  }
  if (spec.table == 1) {
    for (const auto& a : spec.agents.empty() ? AgentNames() : spec.agents) {
      if (!Contains(AgentNames(), a)) {
        throw std::invalid_argument("--agents: '" + a + "' is not one of " + Joined(AgentNames()));
      }
      rows.push_back({a, {"agent.kind=" + KindOf(a)}});
    }
  } else {
    for (const char* r : {"A", "B", "C", "D", "E", "F"}) rows.push_back({r, AblationSettings(r)});
  }
  for (const auto& [row, row_settings] : rows) {
    for (int seed = 1; seed <= spec.seeds; ++seed) {
      std::vector<std::string> settings = row_settings;
      settings.insert(settings.end(), budget.begin(), budget.end());
      settings.insert(settings.end(), spec.overrides.begin(), spec.overrides.end());
      const std::string tag = "seed" + std::to_string(seed);
      if (train_on) {
        cells.push_back({row + "/" + train_on->name + "/" + tag, row, false, seed, *train_on, settings, scenarios});
      } else {
        for (const auto& s : scenarios)
          cells.push_back({row + "/" + s.name + "/" + tag, row, false, seed, s, settings, {s}});
      }
    }
  }
  return cells;
}

}  // namespace dtd3::app::experiment
