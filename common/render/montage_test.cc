#include "common/render/montage.h"

#include <cairo.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

namespace dtd3::render {
namespace {

namespace fs = std::filesystem;

// A solid-colour PNG of w x h.
void Solid(const std::string& path, int w, int h, double r, double g, double b) {
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> s(
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h), cairo_surface_destroy);
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo_create(s.get()), cairo_destroy);
  cairo_set_source_rgb(cr.get(), r, g, b);
  cairo_paint(cr.get());
  ASSERT_EQ(cairo_surface_write_to_png(s.get(), path.c_str()), CAIRO_STATUS_SUCCESS);
}

// The colour at (x, y) of a PNG, as 0xRRGGBB.
uint32_t Pixel(const std::string& path, int x, int y) {
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> s(
      cairo_image_surface_create_from_png(path.c_str()), cairo_surface_destroy);
  const unsigned char* row = cairo_image_surface_get_data(s.get()) + y * cairo_image_surface_get_stride(s.get());
  return reinterpret_cast<const uint32_t*>(row)[x] & 0xFFFFFF;
}

TEST(MontageTest, EachPictureIsScaledIntoItsTileInOrder) {
  const fs::path dir = fs::temp_directory_path() / ("dtd3_montage_" + std::to_string(getpid()));
  fs::create_directories(dir);
  Solid((dir / "red.png").string(), 640, 640, 1, 0, 0);
  Solid((dir / "blue.png").string(), 200, 200, 0, 0, 1);
  const std::string out = (dir / "montage.png").string();
  WriteMontagePng({(dir / "red.png").string(), (dir / "blue.png").string(), (dir / "missing.png").string()},
                  {"a", "b", "c"}, 2, "episode 0", out, 100);
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> s(cairo_image_surface_create_from_png(out.c_str()),
                                                                       cairo_surface_destroy);
  ASSERT_EQ(cairo_surface_status(s.get()), CAIRO_STATUS_SUCCESS);
  EXPECT_EQ(cairo_image_surface_get_width(s.get()), 200);            // 2 columns of 100
  EXPECT_EQ(cairo_image_surface_get_height(s.get()), 36 + 2 * 124);  // title + 2 rows of label + tile
  EXPECT_EQ(Pixel(out, 50, 36 + 24 + 50), 0xFF0000u);                // tile 0: red, scaled down
  EXPECT_EQ(Pixel(out, 150, 36 + 24 + 50), 0x0000FFu);               // tile 1: blue, scaled down
  EXPECT_EQ(Pixel(out, 50, 36 + 124 + 24 + 80), 0xFFFFFFu);          // tile 2: blank, no picture
  EXPECT_THROW(WriteMontagePng({"x"}, {}, 1, "", out), std::invalid_argument);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dtd3::render
