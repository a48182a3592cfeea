// For tests: what a PNG file claims to be (signature and the IHDR chunk,
// read byte by byte) and what it shows (pixels decoded by Cairo, counted
// against the white background and against a colour).
#ifndef DTD3_COMMON_PLOT_PNG_TEST_UTIL_H_
#define DTD3_COMMON_PLOT_PNG_TEST_UTIL_H_

#include <cairo.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace dtd3::plot::testing {

struct PngInfo {
  bool signature_ok = false;  // the 8-byte PNG signature, then an IHDR chunk
  uint32_t width = 0, height = 0;
  size_t bytes = 0;
  int64_t non_white = -1;  // pixels that are not the white background; -1 if Cairo cannot decode it
};

inline uint32_t BigEndian32(const std::vector<unsigned char>& b, size_t at) {
  return (uint32_t{b[at]} << 24) | (uint32_t{b[at + 1]} << 16) | (uint32_t{b[at + 2]} << 8) | uint32_t{b[at + 3]};
}

inline PngInfo InspectPng(const std::string& path) {
  PngInfo info;
  std::ifstream in(path, std::ios::binary);
  const std::vector<unsigned char> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  info.bytes = b.size();
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() < 33) return info;
  for (int i = 0; i < 8; ++i) {
    if (b[i] != kSignature[i]) return info;
  }
  // Chunk 1: length (13), "IHDR", width, height, ...
  if (BigEndian32(b, 8) != 13 || std::string(b.begin() + 12, b.begin() + 16) != "IHDR") return info;
  info.signature_ok = true;
  info.width = BigEndian32(b, 16);
  info.height = BigEndian32(b, 20);
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  if (cairo_surface_status(s) == CAIRO_STATUS_SUCCESS) {
    info.non_white = 0;
    const int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
    const int stride = cairo_image_surface_get_stride(s);
    const unsigned char* data = cairo_image_surface_get_data(s);
    for (int y = 0; y < h; ++y) {
      const auto* row = reinterpret_cast<const uint32_t*>(data + static_cast<size_t>(y) * stride);
      for (int x = 0; x < w; ++x) info.non_white += (row[x] & 0xffffffu) != 0xffffffu;
    }
  }
  cairo_surface_destroy(s);
  return info;
}

// Pixels within `tolerance` (per channel, 0-255) of the colour r, g, b.
inline int64_t CountColour(const std::string& path, int r, int g, int b, int tolerance = 24) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  int64_t n = -1;
  if (cairo_surface_status(s) == CAIRO_STATUS_SUCCESS) {
    n = 0;
    const int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
    const int stride = cairo_image_surface_get_stride(s);
    const unsigned char* data = cairo_image_surface_get_data(s);
    for (int y = 0; y < h; ++y) {
      const auto* row = reinterpret_cast<const uint32_t*>(data + static_cast<size_t>(y) * stride);
      for (int x = 0; x < w; ++x) {
        const int pr = (row[x] >> 16) & 255, pg = (row[x] >> 8) & 255, pb = row[x] & 255;
        n += std::abs(pr - r) <= tolerance && std::abs(pg - g) <= tolerance && std::abs(pb - b) <= tolerance;
      }
    }
  }
  cairo_surface_destroy(s);
  return n;
}

}  // namespace dtd3::plot::testing

#endif  // DTD3_COMMON_PLOT_PNG_TEST_UTIL_H_
