#include "common/render/episode_renderer.h"

#include <cairo.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

namespace dtd3::render {
namespace {

// One threat flying east along y = 50 while the UAV flies north.
eval::EpisodeTrace StraightTrace(bool with_estimates) {
  eval::EpisodeTrace t;
  t.goal = {50, 90};
  t.threat_radius_m = 1.0;
  t.threats.resize(1);
  for (int s = 0; s <= 60; ++s) {
    const double x = s;
    t.uav.push_back({50, 10 + x});
    t.threats[0].push_back({10 + x, 50});
    if (with_estimates && s < 60) {
      env::TrackEstimate e;
      e.track_id = 0;
      e.estimate = {10 + x + 0.5, 50.5};
      e.has_prediction = true;
      e.predicted = {30 + x, 50};  // 20 m ahead
      e.confidence = s < 30 ? 0.9 : 0.1;
      t.estimates.push_back({e});
    }
  }
  return t;
}

// Pixels of a PNG that are not white.
int InkedPixels(const std::string& path) {
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> s(
      cairo_image_surface_create_from_png(path.c_str()), cairo_surface_destroy);
  EXPECT_EQ(cairo_surface_status(s.get()), CAIRO_STATUS_SUCCESS) << path;
  if (cairo_surface_status(s.get()) != CAIRO_STATUS_SUCCESS) return -1;
  cairo_surface_flush(s.get());
  const unsigned char* data = cairo_image_surface_get_data(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  int inked = 0;
  for (int y = 0; y < cairo_image_surface_get_height(s.get()); ++y) {
    const auto* row = reinterpret_cast<const uint32_t*>(data + y * stride);
    for (int x = 0; x < cairo_image_surface_get_width(s.get()); ++x) inked += (row[x] & 0xffffff) != 0xffffff;
  }
  return inked;
}

TEST(EpisodeRendererTest, DrawsTheFrontEndsEstimatesAndPredictionsWhenTheTraceHasThem) {
  const auto dir = std::filesystem::temp_directory_path() / ("dtd3_render_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string plain = (dir / "plain.png").string(), beliefs = (dir / "beliefs.png").string();
  RenderEpisodePng(StraightTrace(false), 100, 3, "plain", plain);
  RenderEpisodePng(StraightTrace(true), 100, 3, "beliefs", beliefs);
  const int plain_ink = InkedPixels(plain), beliefs_ink = InkedPixels(beliefs);
  EXPECT_GT(plain_ink, 1000);
  // Six rings (every 10 steps), their joins, the dashed path and the legend.
  EXPECT_GT(beliefs_ink, plain_ink + 500);
  EXPECT_THROW(RenderEpisodePng(StraightTrace(true), 100, 3, "x", (dir / "missing" / "x.png").string()),
               std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dtd3::render
