#include "common/render/episode_renderer.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace dtd3::render {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMarginPx = 40.0;  // room for the title
constexpr int kPredictionEvery = 10;  // steps between drawn predictions
constexpr double kUncertainRingM = 6.0;  // ring radius added at confidence 0

struct Palette {
  double r, g, b;
};
constexpr Palette kThreatColours[] = {
    {0.85, 0.15, 0.15}, {0.9, 0.5, 0.0}, {0.6, 0.1, 0.6}, {0.75, 0.3, 0.45}, {0.5, 0.35, 0.1}};

}  // namespace

void RenderEpisodePng(const eval::EpisodeTrace& trace, double arena_size_m, double goal_radius_m,
                      const std::string& title, const std::string& path, int size_px) {
  const int width = size_px;
  const int height = size_px + static_cast<int>(kMarginPx);
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height), cairo_surface_destroy);
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> owner(cairo_create(surface.get()), cairo_destroy);
  cairo_t* cr = owner.get();

  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_font_size(cr, 15);
  cairo_move_to(cr, 10, 26);
  cairo_show_text(cr, title.c_str());

  // World to pixels: y up.
  const double scale = (size_px - 20) / arena_size_m;
  const double ox = 10, oy = kMarginPx + 10;
  auto px = [&](env::Vec2 p) { return std::pair<double, double>{ox + p.x * scale, oy + (arena_size_m - p.y) * scale}; };

  cairo_set_line_width(cr, 1.5);
  cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
  cairo_rectangle(cr, ox, oy, arena_size_m * scale, arena_size_m * scale);
  cairo_stroke(cr);

  for (const auto& s : trace.statics) {
    const auto [x, y] = px(s.pos);
    cairo_arc(cr, x, y, s.radius_m * scale, 0, 2 * kPi);
    cairo_set_source_rgb(cr, 0.55, 0.55, 0.6);
    cairo_fill(cr);
  }
  for (size_t j = 0; j < trace.threats.size(); ++j) {
    const auto& path_j = trace.threats[j];
    if (path_j.empty()) continue;
    const Palette c = kThreatColours[j % 5];
    cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.6);
    cairo_set_line_width(cr, 1.2);
    for (size_t t = 0; t < path_j.size(); ++t) {
      const auto [x, y] = px(path_j[t]);
      t == 0 ? cairo_move_to(cr, x, y) : cairo_line_to(cr, x, y);
    }
    cairo_stroke(cr);
    const auto [x, y] = px(path_j.back());
    cairo_arc(cr, x, y, std::max(trace.threat_radius_m * scale, 2.0), 0, 2 * kPi);
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_fill(cr);
  }
  // The perception front end's beliefs: each track's estimated path
  // (dashed) and, every kPredictionEvery steps, the predicted position h
  // steps ahead as a ring joined to the estimate it was made from; a
  // confident prediction is small and dark, an unsure one wide and faint.
  if (!trace.estimates.empty()) {
    const double dashes[] = {4.0, 3.0};
    cairo_set_line_width(cr, 1.0);
    for (int id = 0; id < env::kDynamicSlots; ++id) {
      const Palette c = kThreatColours[id % 5];
      cairo_set_source_rgba(cr, c.r * 0.6, c.g * 0.6, c.b * 0.6, 0.9);
      cairo_set_dash(cr, dashes, 2, 0);
      bool drawing = false;
      for (const auto& step : trace.estimates) {
        const env::TrackEstimate* e = nullptr;
        for (const auto& candidate : step) {
          if (candidate.track_id == id) e = &candidate;
        }
        if (e == nullptr) {
          drawing = false;
          continue;
        }
        const auto [x, y] = px(e->estimate);
        drawing ? cairo_line_to(cr, x, y) : cairo_move_to(cr, x, y);
        drawing = true;
      }
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
      for (size_t t = 0; t < trace.estimates.size(); t += kPredictionEvery) {
        for (const auto& e : trace.estimates[t]) {
          if (e.track_id != id || !e.has_prediction) continue;
          const double conf = std::clamp(e.confidence, 0.0, 1.0);
          const auto [ex, ey] = px(e.estimate);
          const auto [qx, qy] = px(e.predicted);
          cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.25 + 0.6 * conf);
          cairo_move_to(cr, ex, ey);
          cairo_line_to(cr, qx, qy);
          cairo_stroke(cr);
          const double ring_m = trace.threat_radius_m + (1.0 - conf) * kUncertainRingM;
          cairo_arc(cr, qx, qy, std::max(ring_m * scale, 2.0), 0, 2 * kPi);
          cairo_stroke(cr);
        }
      }
    }
    cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, 11);
    cairo_move_to(cr, 10, kMarginPx - 2);
    cairo_show_text(cr,
                    "dashed: filter estimate; rings: predicted position (small and dark = confident), "
                    "every 10 steps");
  }
  {  // goal
    const auto [x, y] = px(trace.goal);
    cairo_arc(cr, x, y, goal_radius_m * scale, 0, 2 * kPi);
    cairo_set_source_rgba(cr, 0.1, 0.7, 0.2, 0.5);
    cairo_fill(cr);
  }
  if (!trace.uav.empty()) {
    cairo_set_source_rgb(cr, 0.1, 0.3, 0.9);
    cairo_set_line_width(cr, 2.0);
    for (size_t t = 0; t < trace.uav.size(); ++t) {
      const auto [x, y] = px(trace.uav[t]);
      t == 0 ? cairo_move_to(cr, x, y) : cairo_line_to(cr, x, y);
    }
    cairo_stroke(cr);
    const auto [sx, sy] = px(trace.uav.front());
    cairo_rectangle(cr, sx - 4, sy - 4, 8, 8);
    cairo_fill(cr);
  }
  if (cairo_surface_write_to_png(surface.get(), path.c_str()) != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error("cannot write " + path);
  }
}

}  // namespace dtd3::render
