// tables.h: cells.csv, table<N>.csv and table<N>.md.
#include "app/experiment/tables.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/experiment/stats.h"

namespace dtd3::app::experiment {
namespace fs = std::filesystem;
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  return out;
}

std::string Fixed(double v, int digits = 3) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// Our agent names -> the paper's column names.
const std::map<std::string, std::string>& PaperColumns() {
  static const std::map<std::string, std::string> columns = {{"ddpg", "DDPG"},     {"sac", "SAC"},
                                                             {"td3", "TD3"},       {"itd3", "I-TD3"},
                                                             {"td3_ee", "TD3_EE"}, {"dynamic_td3", "Dynamic_TD3"}};
  return columns;
}

}  // namespace

double JsonValue(const std::string& json, const std::string& key, double fallback) {
  const std::string needle = "\"" + key + "\"";
  size_t at = json.find(needle);
  if (at == std::string::npos) return fallback;
  at += needle.size();
  while (at < json.size() && (json[at] == ' ' || json[at] == ':')) ++at;
  char* end = nullptr;
  const double v = std::strtod(json.c_str() + at, &end);
  return end == json.c_str() + at ? fallback : v;
}

std::vector<EvalRow> CollectRows(const std::vector<PlannedCell>& cells, const std::string& out_dir,
                                 const std::map<std::string, double>& cost_limits) {
  std::vector<EvalRow> rows;
  for (const auto& p : cells) {
    if (!CellDone(out_dir, p.cell.id)) continue;
    for (const auto& s : p.cell.eval_scenarios) {
      const std::string report = ReportPath(out_dir, p.cell.id, s.name);
      if (!fs::exists(report)) continue;  // a finished cell not yet evaluated on a scenario added since
      const std::string json = ReadFile(report);
      EvalRow r;
      r.cell_id = p.cell.id;
      r.row = p.cell.row;
      r.scenario = s.name;
      r.planner = p.cell.planner;
      r.seed = p.cell.seed;
      r.episodes = static_cast<int>(JsonValue(json, "episodes", 0));
      r.success = JsonValue(json, "success_rate", 0);
      r.collision = JsonValue(json, "collision_rate", 0);
      r.out_of_bounds = JsonValue(json, "out_of_bounds_rate", 0);
      r.timeout = JsonValue(json, "timeout_rate", 0);
      r.flight_time_s = JsonValue(json, "flight_time_s", 0);
      r.trajectory_m = JsonValue(json, "trajectory_m", 0);
      r.energy = JsonValue(json, "energy", 0);
      r.mean_cost = JsonValue(json, "mean_cost", 0);
      const auto limit = cost_limits.find(s.name);
      r.cost_limit = limit == cost_limits.end() ? 0 : limit->second;
      rows.push_back(r);
    }
  }
  return rows;
}

std::map<std::pair<std::string, std::string>, double> PaperSuccess(int table, const std::string& paper_dir) {
  std::map<std::pair<std::string, std::string>, double> out;
  std::ifstream in(paper_dir + (table == 1 ? "/paper_results.csv" : "/paper_ablation.csv"));
  std::string line;
  if (!std::getline(in, line)) return out;
  const std::vector<std::string> header = SplitCsv(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> f = SplitCsv(line);
    if (f.size() != header.size()) continue;
    if (table == 1) {
      if (f[2] != "success_rate") continue;
      for (const auto& [ours, theirs] : PaperColumns()) {
        for (size_t c = 3; c < header.size(); ++c) {
          if (header[c] == theirs) out[{f[1], ours}] = std::atof(f[c].c_str());
        }
      }
    } else {
      out[{"s3d5", f[0]}] = std::atof(f.back().c_str());  // row,...,success_rate
    }
  }
  return out;
}

TableText RenderTables(int table, const std::vector<EvalRow>& rows,
                       const std::map<std::pair<std::string, std::string>, double>& paper, const std::string& header) {
  TableText t;
  t.cells_csv =
      "cell,row,scenario,seed,episodes,success,success_low95,success_high95,collision,out_of_bounds,timeout,"
      "flight_time_s,trajectory_m,energy,mean_cost,cost_limit\n";
  for (const auto& r : rows) {
    const Interval w = WilsonInterval(static_cast<int>(std::lround(r.success * r.episodes)), r.episodes);
    t.cells_csv += r.cell_id + "," + r.row + "," + r.scenario + "," + std::to_string(r.seed) + "," +
                   std::to_string(r.episodes) + "," + Fixed(r.success) + "," + Fixed(w.low) + "," + Fixed(w.high) +
                   "," + Fixed(r.collision) + "," + Fixed(r.out_of_bounds) + "," + Fixed(r.timeout) + "," +
                   Fixed(r.flight_time_s, 2) + "," + Fixed(r.trajectory_m, 2) + "," + Fixed(r.energy, 2) + "," +
                   Fixed(r.mean_cost, 2) + "," + Fixed(r.cost_limit, 2) + "\n";
  }
  // Groups in first-seen order: (scenario, row).
  std::vector<std::pair<std::string, std::string>> keys;
  std::map<std::pair<std::string, std::string>, std::vector<const EvalRow*>> groups;
  for (const auto& r : rows) {
    const auto key = std::make_pair(r.scenario, r.row);
    if (groups[key].empty()) keys.push_back(key);
    groups[key].push_back(&r);
  }
  std::map<std::string, double> mpc;  // scenario -> our MPC's success
  for (const auto& r : rows) {
    if (r.planner && r.row == "mpc") mpc[r.scenario] = r.success;
  }
  std::stable_sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  t.table_csv =
      "scenario,row,seeds,success_mean,success_sd,success_min,success_max,success_low95,success_high95,collision,"
      "mean_cost,cost_limit,flight_time_s,trajectory_m,energy,paper_success,mpc_success\n";
  t.markdown =
      header + "\n\n| scenario | " + std::string(table == 1 ? "agent or planner" : "row") +
      " | seeds | success: mean (sd) [min-max] | pooled 95 % | collision | mean cost (limit) | flight "
      "time s | trajectory m | energy | paper | our MPC |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& key : keys) {
    const auto& g = groups[key];
    std::vector<double> success;
    double collision = 0, cost = 0, flight = 0, trajectory = 0, energy = 0;
    int wins = 0, episodes = 0;
    for (const EvalRow* r : g) {
      success.push_back(r->success);
      collision += r->collision;
      cost += r->mean_cost;
      flight += r->flight_time_s;
      trajectory += r->trajectory_m;
      energy += r->energy;
      wins += static_cast<int>(std::lround(r->success * r->episodes));
      episodes += r->episodes;
    }
    const double n = static_cast<double>(g.size());
    const Spread s = MeanAndSpread(success);
    const Interval w = WilsonInterval(wins, episodes);
    const auto paper_it = paper.find(key);
    const std::string paper_text = paper_it == paper.end() ? "" : Fixed(paper_it->second, 2);
    const auto mpc_it = mpc.find(key.first);
    const std::string mpc_text = mpc_it == mpc.end() ? "" : Fixed(mpc_it->second);
    const double limit = g.front()->cost_limit;
    t.table_csv += key.first + "," + key.second + "," + std::to_string(s.n) + "," + Fixed(s.mean) + "," +
                   Fixed(s.stddev) + "," + Fixed(s.min) + "," + Fixed(s.max) + "," + Fixed(w.low) + "," +
                   Fixed(w.high) + "," + Fixed(collision / n) + "," + Fixed(cost / n, 2) + "," + Fixed(limit, 2) + "," +
                   Fixed(flight / n, 2) + "," + Fixed(trajectory / n, 2) + "," + Fixed(energy / n, 2) + "," +
                   paper_text + "," + mpc_text + "\n";
    t.markdown += "| " + key.first + " | " + key.second + " | " + std::to_string(s.n) + " | " + Fixed(s.mean) + " (" +
                  Fixed(s.stddev) + ") [" + Fixed(s.min) + "-" + Fixed(s.max) + "] | " + Fixed(w.low) + "-" +
                  Fixed(w.high) + " | " + Fixed(collision / n) + " | " + Fixed(cost / n, 2) + " (" + Fixed(limit, 1) +
                  ") | " + Fixed(flight / n, 1) + " | " + Fixed(trajectory / n, 1) + " | " + Fixed(energy / n, 1) +
                  " | " + (paper_text.empty() ? "-" : paper_text) + " | " + (mpc_text.empty() ? "-" : mpc_text) +
                  " |\n";
  }
  return t;
}

}  // namespace dtd3::app::experiment
