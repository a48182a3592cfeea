// Line charts as PNG with Cairo: a frame with "nice" ticks (1, 2 or 5 times
// a power of ten) and light grid lines, tick labels (k and M suffixes for
// large values), axis labels, a title (shrunk, then shortened from the left,
// to fit) and, when several series share the chart, a legend to the right of
// the plot area. Points that are not finite are not drawn; a chart with no
// point says "no data". A series of one point, or of a few, is also drawn as
// dots. A series with a band gets it filled, lighter, under its line.
// Safe to call from one thread at a time.
#ifndef DTD3_COMMON_PLOT_LINE_CHART_H_
#define DTD3_COMMON_PLOT_LINE_CHART_H_

#include <string>
#include <vector>

namespace dtd3::plot {

struct LineSeries {
  std::string label;
  std::vector<double> x, y;  // same length
  // Optional: a band from band_low to band_high at each x (same length as
  // x, e.g. the min and max over seeds), filled in the series' colour.
  std::vector<double> band_low, band_high;
};

struct LineChart {
  std::string title;
  std::string x_label, y_label;
  std::vector<LineSeries> series;
  // Ranges fitted to the data are widened to include 0 (e.g. for step
  // counts and throughputs).
  bool x_includes_zero = false, y_includes_zero = false;
  // A fixed y range (e.g. [0, 1] for rates) instead of one fitted to the data.
  bool fixed_y = false;
  double y_min = 0, y_max = 1;
};

// Tick positions covering [lo, hi] with about `target` intervals.
struct Ticks {
  double step = 1;
  std::vector<double> values;
};
Ticks NiceTicks(double lo, double hi, int target = 6);

// One chart per file. Throws std::runtime_error if the file cannot be
// written, std::invalid_argument for a size outside [64, 8192] pixels.
void WriteLineChartPng(const LineChart& chart, const std::string& path, int width_px = 800, int height_px = 480);

// Several charts in a grid of `columns` under one `title`.
void WriteChartGridPng(const std::vector<LineChart>& charts, int columns, const std::string& title,
                       const std::string& path, int cell_width_px = 560, int cell_height_px = 340);

}  // namespace dtd3::plot

#endif  // DTD3_COMMON_PLOT_LINE_CHART_H_
