#include "common/render/montage.h"

#include <cairo.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

namespace dtd3::render {
namespace {

constexpr int kTitlePx = 36;
constexpr int kLabelPx = 24;

}  // namespace

void WriteMontagePng(const std::vector<std::string>& pictures, const std::vector<std::string>& labels, int columns,
                     const std::string& title, const std::string& path, int tile_px) {
  if (pictures.size() != labels.size()) throw std::invalid_argument("montage: one label per picture");
  if (columns < 1 || tile_px < 64 || tile_px > 4096) throw std::invalid_argument("montage: columns or tile size");
  const int n = static_cast<int>(pictures.size());
  const int cols = std::max(1, std::min(columns, n));
  const int rows = std::max(1, (n + cols - 1) / cols);
  const int width = cols * tile_px, height = kTitlePx + rows * (tile_px + kLabelPx);
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height), cairo_surface_destroy);
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> owner(cairo_create(surface.get()), cairo_destroy);
  cairo_t* cr = owner.get();
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 17);
  cairo_move_to(cr, 10, 25);
  cairo_show_text(cr, title.c_str());
  cairo_set_font_size(cr, 14);
  for (int i = 0; i < n; ++i) {
    const double x = (i % cols) * tile_px, y = kTitlePx + (i / cols) * (tile_px + kLabelPx);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, x + 8, y + 17);
    cairo_show_text(cr, labels[i].c_str());
    std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> picture(
        cairo_image_surface_create_from_png(pictures[i].c_str()), cairo_surface_destroy);
    const int pw = cairo_image_surface_get_width(picture.get()), ph = cairo_image_surface_get_height(picture.get());
    if (cairo_surface_status(picture.get()) != CAIRO_STATUS_SUCCESS || pw <= 0 || ph <= 0) {
      cairo_move_to(cr, x + 8, y + kLabelPx + 20);
      cairo_show_text(cr, "(no picture)");
      continue;
    }
    const double scale = std::min(static_cast<double>(tile_px) / pw, static_cast<double>(tile_px) / ph);
    cairo_save(cr);
    cairo_translate(cr, x, y + kLabelPx);
    cairo_scale(cr, scale, scale);
    cairo_set_source_surface(cr, picture.get(), 0, 0);
    cairo_paint(cr);
    cairo_restore(cr);
  }
  if (cairo_surface_write_to_png(surface.get(), path.c_str()) != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error("cannot write " + path);
  }
}

}  // namespace dtd3::render
