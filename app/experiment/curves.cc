// curves.h: learning curves with a band over seeds.
#include "app/experiment/curves.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include "common/plot/line_chart.h"
#include "common/plot/metrics_series.h"

namespace dtd3::app::experiment {
namespace fs = std::filesystem;

BandCurve Combine(const std::vector<SeedCurve>& seeds, int points) {
  BandCurve band;
  double end = std::numeric_limits<double>::infinity();
  for (const auto& s : seeds) {
    if (s.x.empty()) continue;
    end = std::min(end, s.x.back());
    ++band.seeds;
  }
  if (band.seeds == 0 || points < 2 || !(end > 0)) return band;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < points; ++i) {
    const double x = end * i / (points - 1);
    double sum = 0, lo = nan, hi = nan;
    int n = 0;
    for (const auto& s : seeds) {
      if (s.x.empty()) continue;
      const auto it = std::upper_bound(s.x.begin(), s.x.end(), x);
      if (it == s.x.begin()) continue;  // before this seed's first point
      const double y = s.y[static_cast<size_t>(it - s.x.begin()) - 1];
      sum += y;
      lo = n == 0 ? y : std::min(lo, y);
      hi = n == 0 ? y : std::max(hi, y);
      ++n;
    }
    band.x.push_back(x);
    band.mean.push_back(n == band.seeds ? sum / n : nan);  // only where every seed has a value
    band.low.push_back(n == band.seeds ? lo : nan);
    band.high.push_back(n == band.seeds ? hi : nan);
  }
  return band;
}

std::vector<std::string> WriteCurves(const std::vector<PlannedCell>& cells, const std::string& out_dir) {
  // training scenario -> row -> seeds' curves, in cell order.
  std::vector<std::string> scenarios;
  std::map<std::string, std::vector<std::string>> rows;
  std::map<std::pair<std::string, std::string>, std::vector<SeedCurve>> curves;
  for (const auto& p : cells) {
    const Cell& c = p.cell;
    if (c.planner || !CellDone(out_dir, c.id)) continue;
    const std::string dir = CellDir(out_dir, c.id);
    SeedCurve curve;
    try {
      const plot::RunMetrics m = plot::LoadMetricsFile(dir + "/run/metrics.jsonl");
      const auto learner = m.learner.find(0);
      if (learner == m.learner.end() || learner->second.count("success_rate") == 0) continue;
      const plot::Series& s = learner->second.at("success_rate");
      curve.x = s.x;
      curve.y = s.y;
    } catch (const plot::MetricsError& e) {
      std::fprintf(stderr, "experiment: no curve for %s: %s\n", c.id.c_str(), e.what());
      continue;
    }
    const std::string scenario = c.train.name;
    if (rows.find(scenario) == rows.end()) scenarios.push_back(scenario);
    auto& r = rows[scenario];
    if (std::find(r.begin(), r.end(), c.row) == r.end()) r.push_back(c.row);
    curves[{scenario, c.row}].push_back(std::move(curve));
  }
  std::vector<std::string> pngs;
  std::ofstream csv(out_dir + "/curves.csv.tmp", std::ios::trunc);
  csv << "train_scenario,row,seeds,env_steps,success_mean,success_min,success_max\n";
  for (const auto& scenario : scenarios) {
    plot::LineChart chart;
    chart.title = "training success rate on " + scenario + " (mean over seeds, band min-max)";
    chart.x_label = "total env steps";
    chart.y_label = "success rate";
    chart.fixed_y = true;
    chart.x_includes_zero = true;
    for (const auto& row : rows[scenario]) {
      const BandCurve b = Combine(curves[{scenario, row}]);
      plot::LineSeries s;
      s.label = row + " (" + std::to_string(b.seeds) + (b.seeds == 1 ? " seed)" : " seeds)");
      s.x = b.x;
      s.y = b.mean;
      s.band_low = b.low;
      s.band_high = b.high;
      chart.series.push_back(s);
      for (size_t i = 0; i < b.x.size(); ++i) {
        if (std::isnan(b.mean[i])) continue;
        char line[160];
        std::snprintf(line, sizeof line, "%s,%s,%d,%.0f,%.4f,%.4f,%.4f\n", scenario.c_str(), row.c_str(), b.seeds,
                      b.x[i], b.mean[i], b.low[i], b.high[i]);
        csv << line;
      }
    }
    const std::string png = out_dir + "/curves_" + scenario + ".png";
    plot::WriteLineChartPng(chart, png);
    pngs.push_back(png);
  }
  csv.close();
  fs::rename(out_dir + "/curves.csv.tmp", out_dir + "/curves.csv");
  return pngs;
}

}  // namespace dtd3::app::experiment
