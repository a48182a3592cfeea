#include "common/plot/line_chart.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

namespace dtd3::plot {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Rgb {
  double r, g, b;
};
// Matplotlib's "tab10".
constexpr Rgb kColours[] = {{0.12, 0.47, 0.71}, {1.00, 0.50, 0.05}, {0.17, 0.63, 0.17}, {0.84, 0.15, 0.16},
                            {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29}, {0.89, 0.47, 0.76}, {0.50, 0.50, 0.50},
                            {0.74, 0.74, 0.13}, {0.09, 0.75, 0.81}};
constexpr int kDotsBelow = 40;  // series with fewer points also get dots

struct Rect {
  double x, y, w, h;
};

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using ContextPtr = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

double TextWidth(cairo_t* cr, const std::string& s) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  return e.x_advance;
}

// Draws `s` with its left end at x (align 0), centred (0.5) or right end
// (1), baseline at y.
void Text(cairo_t* cr, const std::string& s, double x, double y, double align) {
  cairo_move_to(cr, x - align * TextWidth(cr, s), y);
  cairo_show_text(cr, s.c_str());
}

// `s` in at most `width` pixels: the font shrinks down to `min_size`, then
// the text loses characters from the left (the end of a path matters most).
std::string FitText(cairo_t* cr, std::string s, double width, double size, double min_size) {
  cairo_set_font_size(cr, size);
  while (TextWidth(cr, s) > width && size > min_size) {
    size -= 0.5;
    cairo_set_font_size(cr, size);
  }
  if (TextWidth(cr, s) <= width) return s;
  while (s.size() > 1 && TextWidth(cr, "..." + s) > width) {
    s.erase(0, 1);
    while (!s.empty() && (static_cast<unsigned char>(s[0]) & 0xc0) == 0x80) s.erase(0, 1);  // whole UTF-8 characters
  }
  return "..." + s;
}

std::string FormatTick(double v, double step, double magnitude) {
  double scale = 1;
  const char* suffix = "";
  if (magnitude >= 1e6) {
    scale = 1e6;
    suffix = "M";
  } else if (magnitude >= 1e4) {
    scale = 1e3;
    suffix = "k";
  }
  if (std::fabs(v) < step * 1e-6) v = 0;  // no "-0"
  const int decimals = std::clamp(static_cast<int>(std::ceil(-std::log10(step / scale) - 1e-9)), 0, 6);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f%s", decimals, v / scale, suffix);
  return buf;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  bool empty() const { return !(lo <= hi); }
  void Add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  // A range of positive width: a single value v becomes v +- max(1, |v|/10).
  void Widen() {
    if (hi > lo) return;
    const double d = std::max(1.0, std::fabs(lo) * 0.1);
    lo -= d;
    hi += d;
  }
};

// Points of `s` that have a band value (0 without a band).
size_t BandPoints(const LineSeries& s) { return std::min({s.x.size(), s.band_low.size(), s.band_high.size()}); }

void DrawChart(cairo_t* cr, const LineChart& chart, Rect box) {
  cairo_save(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);

  // Data ranges over finite points.
  Range xr, yr;
  for (const LineSeries& s : chart.series) {
    const size_t n = std::min(s.x.size(), s.y.size());
    for (size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      xr.Add(s.x[i]);
      yr.Add(s.y[i]);
    }
    for (size_t i = 0; i < BandPoints(s); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.band_low[i]) || !std::isfinite(s.band_high[i])) continue;
      yr.Add(s.band_low[i]);
      yr.Add(s.band_high[i]);
    }
  }
  const bool no_data = xr.empty();
  if (no_data) xr = {0, 1};
  if (chart.x_includes_zero) xr.Add(0);
  if (chart.y_includes_zero && !yr.empty()) yr.Add(0);
  if (chart.fixed_y) {
    yr = {chart.y_min, chart.y_max};
  } else if (yr.empty()) {
    yr = {0, 1};
  }
  if (chart.y_includes_zero && yr.lo == 0 && yr.hi == 0) yr.hi = 1;  // all zeros: no negative axis
  xr.Widen();
  yr.Widen();
  if (!chart.fixed_y) {  // a little room, so extremes do not sit on the frame
    const double pad = 0.02 * (yr.hi - yr.lo);
    if (!chart.y_includes_zero || yr.lo < 0) yr.lo -= pad;
    if (!chart.y_includes_zero || yr.hi > 0) yr.hi += pad;
  }
  const Ticks xt0 = NiceTicks(xr.lo, xr.hi);
  const Ticks yt0 = NiceTicks(yr.lo, yr.hi, 5);
  // Extend to whole ticks, so the frame starts and ends on a labelled value.
  if (!chart.fixed_y) {
    yr.lo = std::floor(yr.lo / yt0.step + 1e-9) * yt0.step;
    yr.hi = std::ceil(yr.hi / yt0.step - 1e-9) * yt0.step;
  }
  xr.lo = std::floor(xr.lo / xt0.step + 1e-9) * xt0.step;
  xr.hi = std::ceil(xr.hi / xt0.step - 1e-9) * xt0.step;
  const Ticks xt = NiceTicks(xr.lo, xr.hi);
  const Ticks yt = NiceTicks(yr.lo, yr.hi, 5);
  const double x_mag = std::max(std::fabs(xr.lo), std::fabs(xr.hi));
  const double y_mag = std::max(std::fabs(yr.lo), std::fabs(yr.hi));

  // Margins from the text they hold.
  const double tick_font = 11, label_font = 12;
  cairo_set_font_size(cr, tick_font);
  double y_tick_w = 0;
  for (double v : yt.values) y_tick_w = std::max(y_tick_w, TextWidth(cr, FormatTick(v, yt.step, y_mag)));
  double legend_w = 0;
  const bool legend = chart.series.size() > 1;
  if (legend) {
    for (const LineSeries& s : chart.series) legend_w = std::max(legend_w, TextWidth(cr, s.label));
    legend_w += 38;
  }
  const double top = 34, bottom = 46;
  const double left = y_tick_w + 34, right = 18 + legend_w;
  const Rect plot{box.x + left, box.y + top, std::max(10.0, box.w - left - right),
                  std::max(10.0, box.h - top - bottom)};
  auto px = [&](double x) { return plot.x + (x - xr.lo) / (xr.hi - xr.lo) * plot.w; };
  auto py = [&](double y) { return plot.y + plot.h - (y - yr.lo) / (yr.hi - yr.lo) * plot.h; };

  // Title.
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  const std::string title = FitText(cr, chart.title, box.w - 16, 14, 9);
  Text(cr, title, box.x + box.w / 2, box.y + 22, 0.5);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);

  // Grid, frame, ticks.
  cairo_set_line_width(cr, 1);
  cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
  for (double v : xt.values) {
    cairo_move_to(cr, std::round(px(v)) + 0.5, plot.y);
    cairo_line_to(cr, std::round(px(v)) + 0.5, plot.y + plot.h);
  }
  for (double v : yt.values) {
    cairo_move_to(cr, plot.x, std::round(py(v)) + 0.5);
    cairo_line_to(cr, plot.x + plot.w, std::round(py(v)) + 0.5);
  }
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
  cairo_rectangle(cr, std::round(plot.x) + 0.5, std::round(plot.y) + 0.5, std::round(plot.w), std::round(plot.h));
  cairo_stroke(cr);
  cairo_set_font_size(cr, tick_font);
  for (double v : xt.values) {
    const double x = std::round(px(v)) + 0.5;
    cairo_move_to(cr, x, plot.y + plot.h);
    cairo_line_to(cr, x, plot.y + plot.h + 4);
    cairo_stroke(cr);
    Text(cr, FormatTick(v, xt.step, x_mag), x, plot.y + plot.h + 16, 0.5);
  }
  for (double v : yt.values) {
    const double y = std::round(py(v)) + 0.5;
    cairo_move_to(cr, plot.x - 4, y);
    cairo_line_to(cr, plot.x, y);
    cairo_stroke(cr);
    Text(cr, FormatTick(v, yt.step, y_mag), plot.x - 6, y + 4, 1);
  }

  // Axis labels.
  cairo_set_font_size(cr, label_font);
  Text(cr, FitText(cr, chart.x_label, plot.w, label_font, 8), plot.x + plot.w / 2, plot.y + plot.h + 36, 0.5);
  cairo_save(cr);
  cairo_translate(cr, box.x + 14, plot.y + plot.h / 2);
  cairo_rotate(cr, -kPi / 2);
  Text(cr, FitText(cr, chart.y_label, plot.h, label_font, 8), 0, 0, 0.5);
  cairo_restore(cr);

  // Series, clipped to the plot area.
  cairo_save(cr);
  cairo_rectangle(cr, plot.x, plot.y, plot.w, plot.h);
  cairo_clip(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (size_t k = 0; k < chart.series.size(); ++k) {
    const LineSeries& s = chart.series[k];
    const Rgb c = kColours[k % (sizeof kColours / sizeof kColours[0])];
    // The band first, under every line: along its top, back along its bottom.
    const size_t band = BandPoints(s);
    if (band > 1) {
      std::vector<size_t> idx;
      for (size_t i = 0; i < band; ++i) {
        if (std::isfinite(s.x[i]) && std::isfinite(s.band_low[i]) && std::isfinite(s.band_high[i])) idx.push_back(i);
      }
      if (idx.size() > 1) {
        cairo_move_to(cr, px(s.x[idx[0]]), py(s.band_high[idx[0]]));
        for (size_t j = 1; j < idx.size(); ++j) cairo_line_to(cr, px(s.x[idx[j]]), py(s.band_high[idx[j]]));
        for (size_t j = idx.size(); j-- > 0;) cairo_line_to(cr, px(s.x[idx[j]]), py(s.band_low[idx[j]]));
        cairo_close_path(cr);
        cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.18);
        cairo_fill(cr);
      }
    }
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, 1.8);
    const size_t n = std::min(s.x.size(), s.y.size());
    bool pen_down = false;
    size_t finite = 0;
    for (size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        pen_down = false;  // a gap
        continue;
      }
      ++finite;
      pen_down ? cairo_line_to(cr, px(s.x[i]), py(s.y[i])) : cairo_move_to(cr, px(s.x[i]), py(s.y[i]));
      pen_down = true;
    }
    cairo_stroke(cr);
    if (finite < kDotsBelow) {
      for (size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        cairo_new_sub_path(cr);
        cairo_arc(cr, px(s.x[i]), py(s.y[i]), 2.6, 0, 2 * kPi);
      }
      cairo_fill(cr);
    }
  }
  cairo_restore(cr);
  if (no_data) {
    cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
    cairo_set_font_size(cr, 14);
    Text(cr, "no data", plot.x + plot.w / 2, plot.y + plot.h / 2, 0.5);
  }

  // Legend.
  if (legend) {
    cairo_set_font_size(cr, tick_font);
    const double lx = plot.x + plot.w + 12;
    for (size_t k = 0; k < chart.series.size(); ++k) {
      const Rgb c = kColours[k % (sizeof kColours / sizeof kColours[0])];
      const double ly = plot.y + 10 + 18 * static_cast<double>(k);
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_set_line_width(cr, 2.5);
      cairo_move_to(cr, lx, ly);
      cairo_line_to(cr, lx + 20, ly);
      cairo_stroke(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      Text(cr, chart.series[k].label, lx + 26, ly + 4, 0);
    }
  }
  cairo_restore(cr);
}

void CheckSize(int w, int h) {
  if (w < 64 || h < 64 || w > 8192 || h > 8192) {
    throw std::invalid_argument("chart size " + std::to_string(w) + "x" + std::to_string(h) +
                                " must be within [64, 8192] pixels");
  }
}

void Write(cairo_surface_t* surface, cairo_t* cr, const std::string& path) {
  if (cairo_status(cr) != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error("cannot draw " + path + ": " + cairo_status_to_string(cairo_status(cr)));
  }
  cairo_surface_flush(surface);
  const cairo_status_t st = cairo_surface_write_to_png(surface, path.c_str());
  if (st != CAIRO_STATUS_SUCCESS) throw std::runtime_error("cannot write " + path + ": " + cairo_status_to_string(st));
}

}  // namespace

Ticks NiceTicks(double lo, double hi, int target) {
  Ticks t;
  if (!std::isfinite(lo) || !std::isfinite(hi) || target < 1) return t;
  if (hi < lo) std::swap(lo, hi);
  const double span = hi - lo;
  if (!(span > 0) || !std::isfinite(span)) {
    t.values = {lo, hi};
    return t;
  }
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  t.step = (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
  const double eps = t.step * 1e-9;
  const double first = std::ceil((lo - eps) / t.step);
  // Bounded: far from zero, first + k may not be representable for every k.
  for (int k = 0; k <= 4 * target + 2; ++k) {
    const double v = (first + k) * t.step;
    if (v > hi + eps) break;
    t.values.push_back(v);
  }
  if (t.values.empty()) t.values = {lo, hi};
  return t;
}

void WriteLineChartPng(const LineChart& chart, const std::string& path, int width_px, int height_px) {
  CheckSize(width_px, height_px);
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width_px, height_px), cairo_surface_destroy);
  ContextPtr owner(cairo_create(surface.get()), cairo_destroy);
  cairo_t* cr = owner.get();
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  DrawChart(cr, chart, {0, 0, static_cast<double>(width_px), static_cast<double>(height_px)});
  Write(surface.get(), cr, path);
}

void WriteChartGridPng(const std::vector<LineChart>& charts, int columns, const std::string& title,
                       const std::string& path, int cell_width_px, int cell_height_px) {
  if (charts.empty()) throw std::invalid_argument("no charts for " + path);
  columns = std::clamp(columns, 1, static_cast<int>(charts.size()));
  const int rows = (static_cast<int>(charts.size()) + columns - 1) / columns;
  const int header = 40;
  const int width = columns * cell_width_px, height = header + rows * cell_height_px;
  CheckSize(cell_width_px, cell_height_px);
  CheckSize(width, height);
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height), cairo_surface_destroy);
  ContextPtr owner(cairo_create(surface.get()), cairo_destroy);
  cairo_t* cr = owner.get();
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  Text(cr, FitText(cr, title, width - 20, 17, 10), width / 2.0, 27, 0.5);
  for (size_t i = 0; i < charts.size(); ++i) {
    const double x = static_cast<double>(static_cast<int>(i) % columns) * cell_width_px;
    const double y = header + static_cast<double>(static_cast<int>(i) / columns) * cell_height_px;
    DrawChart(cr, charts[i], {x, y, static_cast<double>(cell_width_px), static_cast<double>(cell_height_px)});
  }
  Write(surface.get(), cr, path);
}

}  // namespace dtd3::plot
