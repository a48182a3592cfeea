#include "common/plot/run_plots.h"

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "common/plot/line_chart.h"

namespace dtd3::plot {
namespace {

namespace fs = std::filesystem;

constexpr const char* kXLabel = "total env steps (sum over actors)";

struct Field {
  const char* key;
  const char* label;  // legend
};

struct ChartSpec {
  const char* file;  // without .png
  const char* title;
  const char* y_label;
  std::vector<Field> fields;
  bool from_actors = false;
  bool unit_range = false;
  bool y_from_zero = false;
};

const std::vector<ChartSpec>& Specs() {
  static const std::vector<ChartSpec> specs = {
      {"episode_return", "episode return", "mean return of recent episodes", {{"episode_return", "return"}}},
      {"outcome_rates",
       "episode outcomes",
       "fraction of recent episodes",
       {{"success_rate", "success"},
        {"collision_rate", "collision"},
        {"out_of_bounds_rate", "out of bounds"},
        {"timeout_rate", "timeout"}},
       false,
       true},
      {"episode_cost", "episode cost", "mean cost of recent episodes", {{"episode_cost", "cost"}}},
      {"mean_q", "critic Q scale", "mean Q", {{"mean_q", "mean Q"}}},
      // Agent metrics (docs/AGENTS.md): drawn only by runs whose agent reports them.
      {"lambda", "Lagrange multiplier (dynamic_td3)", "lambda", {{"lambda", "lambda"}}, false, false, true},
      {"constraint",
       "constraint (dynamic_td3)",
       "undiscounted cost per episode",
       {{"lagrange_cost", "windowed episode cost J_c"}, {"cost_limit", "cost limit d"}},
       false,
       false,
       true},
      {"temperature", "entropy temperature (sac)", "alpha", {{"alpha", "alpha"}}, false, false, true},
      {"updates_per_s", "learner throughput", "updates/s", {{"updates_per_s", "updates/s"}}, false, false, true},
      // Where the roles' wall time goes (common/util/phase_clock.h).
      {"learner_time",
       "learner wall time",
       "fraction of wall time",
       {{"time_update", "update"},
        {"time_wait_samples", "waiting for samples"},
        {"time_send_priorities", "sending priorities"},
        {"time_publish", "publishing weights"},
        {"time_checkpoint", "checkpoint"},
        {"time_other", "other"}},
       false,
       true},
      {"actor_time",
       "actors' wall time",
       "fraction of wall time, summed over actors",
       {{"time_tick", "tick (env, perception, policy)"},
        {"time_pace", "pace (actor.max_env_steps_per_s)"},
        {"time_credit_wait", "waiting for insert credit"},
        {"time_send", "sending"},
        {"time_weights", "weights"},
        {"time_other", "other"}},
       true,
       false,
       true},
      {"mean_speed_mps", "UAV speed", "mean speed (m/s)", {{"mean_speed_mps", "speed"}}},
      {"env_steps_per_s",
       "actor throughput",
       "env steps/s (sum over actors)",
       {{"env_steps_per_s", "env steps/s"}},
       true,
       false,
       true},
  };
  return specs;
}

// The chart of `spec`, or false if none of its fields was reported.
bool BuildChart(const ChartSpec& spec, const RunMetrics& m, LineChart* chart) {
  chart->x_label = kXLabel;
  chart->y_label = spec.y_label;
  chart->x_includes_zero = true;
  chart->y_includes_zero = spec.y_from_zero;
  chart->fixed_y = spec.unit_range;
  chart->y_min = 0;
  chart->y_max = 1;
  bool present = false;
  for (const Field& f : spec.fields) {
    if (spec.from_actors) {
      const auto it = m.actor_sum.find(f.key);
      if (it == m.actor_sum.end()) continue;
      present = true;
      chart->series.push_back({f.label, it->second.x, it->second.y, {}, {}});
      continue;
    }
    for (const auto& [id, fields] : m.learner) {
      const auto it = fields.find(f.key);
      if (it == fields.end()) continue;
      present = true;
      std::string label = f.label;
      if (m.learner.size() > 1) label += " (learner " + std::to_string(id) + ")";
      chart->series.push_back({label, it->second.x, it->second.y, {}, {}});
    }
  }
  return present;
}

}  // namespace

RunPlots PlotRun(const std::string& run_dir, const std::string& out_dir) {
  std::error_code ec;
  if (run_dir.empty()) throw MetricsError("the run directory is an empty path");
  if (!fs::exists(run_dir, ec)) throw MetricsError(run_dir + ": no such run directory");
  if (!fs::is_directory(run_dir, ec)) throw MetricsError(run_dir + ": not a directory");
  RunPlots plots;
  plots.metrics_path = (fs::path(run_dir) / "metrics.jsonl").string();
  if (!fs::is_regular_file(plots.metrics_path, ec)) {
    throw MetricsError(plots.metrics_path + ": no such file (dtd3 launch writes it while a run goes on)");
  }
  plots.metrics = LoadMetricsFile(plots.metrics_path);

  // The run as the user named it, without a trailing slash.
  std::string name = run_dir;
  while (name.size() > 1 && name.back() == '/') name.pop_back();
  std::vector<std::pair<std::string, LineChart>> charts;
  for (const ChartSpec& spec : Specs()) {
    LineChart chart;
    if (BuildChart(spec, plots.metrics, &chart)) {
      chart.title = spec.title;
      charts.emplace_back(spec.file, std::move(chart));
    }
  }
  if (charts.empty()) {
    throw MetricsError(plots.metrics_path + ": no actor or learner status with a field to plot (" +
                       std::to_string(plots.metrics.replay_records) + " replay statuses only)");
  }

  const fs::path out = out_dir.empty() ? fs::path(run_dir) / "plots" : fs::path(out_dir);
  fs::create_directories(out, ec);
  if (ec) throw std::runtime_error("cannot create " + out.string() + ": " + ec.message());
  std::vector<LineChart> grid;
  for (auto& [file, chart] : charts) {
    grid.push_back(chart);  // the grid's title names the run
    chart.title = name + ": " + chart.title;
    const std::string path = (out / (file + ".png")).string();
    WriteLineChartPng(chart, path);
    plots.pngs.push_back(path);
  }
  char steps[32];
  std::snprintf(steps, sizeof steps, "%.0f", plots.metrics.total_env_steps);
  const std::string overview = (out / "overview.png").string();
  WriteChartGridPng(grid, 2, name + ": training curves (" + steps + " env steps)", overview);
  plots.pngs.push_back(overview);
  return plots;
}

std::string Summary(const RunPlots& plots) {
  const RunMetrics& m = plots.metrics;
  char steps[32];
  std::snprintf(steps, sizeof steps, "%.0f", m.total_env_steps);
  std::string s = "read " + plots.metrics_path + ": " + std::to_string(m.lines) + " lines (" +
                  std::to_string(m.actor_records) + " actor, " + std::to_string(m.learner_records) + " learner, " +
                  std::to_string(m.replay_records) + " replay statuses), " + std::to_string(m.skipped) + " skipped";
  if (m.skipped > 0) {
    s += " (valid JSON but not a status; first: line " + std::to_string(m.first_skipped_line) + ", " +
         m.first_skipped_reason + ")";
  }
  if (m.non_finite_values > 0) s += ", " + std::to_string(m.non_finite_values) + " non-finite values not drawn";
  s += "; " + std::string(steps) + " env steps";
  return s;
}

}  // namespace dtd3::plot
