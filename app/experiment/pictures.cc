#include "app/experiment/pictures.h"

#include <cstdio>
#include <filesystem>
#include <map>

#include "common/render/montage.h"

namespace dtd3::app::experiment {
namespace {

namespace fs = std::filesystem;

std::string EpisodeFile(const std::string& dir, int e) {
  char name[32];
  std::snprintf(name, sizeof name, "episode_%04d.png", e);
  return dir + "/" + name;
}

}  // namespace

std::vector<std::string> WritePictures(const std::vector<PlannedCell>& cells, const RunnerOptions& o,
                                       Executor* executor, int episodes, std::vector<std::string>* failed) {
  std::vector<std::string> written;
  if (episodes <= 0) return written;
  // Scenario name -> its definition, in the plan's order.
  std::vector<Scenario> scenarios;
  for (const PlannedCell& p : cells) {
    for (const Scenario& s : p.cell.eval_scenarios) {
      bool seen = false;
      for (const Scenario& t : scenarios) seen = seen || t.name == s.name;
      if (!seen) scenarios.push_back(s);
    }
  }
  for (const Scenario& scenario : scenarios) {
    // Per row, its lowest-seed finished cell evaluated on this scenario.
    std::vector<std::string> rows;
    std::map<std::string, const Cell*> chosen;
    for (const PlannedCell& p : cells) {
      const Cell& c = p.cell;
      bool evaluates = false;
      for (const Scenario& s : c.eval_scenarios) evaluates = evaluates || s.name == scenario.name;
      if (!evaluates || !CellDone(o.out_dir, c.id)) continue;
      auto it = chosen.find(c.row);
      if (it == chosen.end()) {
        rows.push_back(c.row);
        chosen[c.row] = &c;
      } else if (c.seed < it->second->seed) {
        it->second = &c;
      }
    }
    if (rows.empty()) continue;
    std::vector<std::string> dirs, labels;
    for (const std::string& row : rows) {
      const Cell& c = *chosen[row];
      const std::string cell_dir = CellDir(o.out_dir, c.id);
      const std::string dir = cell_dir + "/pictures_" + scenario.name;
      if (!fs::exists(EpisodeFile(dir, episodes - 1))) {
        std::vector<std::string> argv = EvalCommand(c, scenario, o, cell_dir, episodes);
        argv.insert(argv.end(), {"--render", dir, "--render-episodes", std::to_string(episodes)});
        const int rc = executor->Run(argv, cell_dir + "/pictures_" + scenario.name + ".log", {});
        if (rc != 0 && failed != nullptr) {
          failed->push_back(c.id + ": pictures on " + scenario.name + " exited with status " + std::to_string(rc));
        }
      }
      dirs.push_back(dir);
      labels.push_back(c.planner ? row : row + " (seed " + std::to_string(c.seed) + ")");
    }
    for (int e = 0; e < episodes; ++e) {
      std::vector<std::string> pictures;
      for (const std::string& dir : dirs) pictures.push_back(EpisodeFile(dir, e));
      const std::string path = o.out_dir + "/episodes_" + scenario.name + "_" + std::to_string(e) + ".png";
      render::WriteMontagePng(pictures, labels, 4,
                              scenario.name + ", episode " + std::to_string(e) + " of --seed " +
                                  std::to_string(o.eval_seed) + ": every row on the same episode",
                              path, 360);
      written.push_back(path);
    }
  }
  return written;
}

}  // namespace dtd3::app::experiment
