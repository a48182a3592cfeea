#include "common/env/rng.h"

namespace dtd3::env {
namespace {

// Doornik (2005), "An Improved Ziggurat Method to Generate Normal Random
// Samples": 128 layers of equal area kZigV under exp(-x^2 / 2).
constexpr int kLayers = 128;
constexpr double kZigR = 3.442619855899;       // start of the tail
constexpr double kZigV = 9.91256303526217e-3;  // area of every layer

ZigguratTables MakeTables() {
  ZigguratTables t{};
  double f = std::exp(-0.5 * kZigR * kZigR);
  t.x[0] = kZigV / f;  // base layer: rectangle plus tail
  t.x[1] = kZigR;
  t.x[kLayers] = 0.0;
  for (int i = 2; i < kLayers; ++i) {
    t.x[i] = std::sqrt(-2.0 * std::log(kZigV / t.x[i - 1] + f));
    f = std::exp(-0.5 * t.x[i] * t.x[i]);
  }
  for (int i = 0; i < kLayers; ++i) t.r[i] = t.x[i + 1] / t.x[i];
  return t;
}

}  // namespace

const ZigguratTables& GetZigguratTables() {
  static const ZigguratTables tables = MakeTables();
  return tables;
}

double Rng::NormalSlow(int layer, double u) {
  for (;;) {
    if (layer == 0) {
      // Tail beyond kZigR (Marsaglia 1964).
      double x, y;
      do {
        x = std::log(UniformOpen()) / kZigR;
        y = std::log(UniformOpen());
      } while (-2.0 * y < x * x);
      return u < 0.0 ? x - kZigR : kZigR - x;
    }
    // Wedge of layer `layer`: accept if a uniform height lies under the curve.
    const double x = u * zig_->x[layer];
    const double f0 = std::exp(-0.5 * (zig_->x[layer] * zig_->x[layer] - x * x));
    const double f1 = std::exp(-0.5 * (zig_->x[layer + 1] * zig_->x[layer + 1] - x * x));
    if (f1 + Uniform() * (f0 - f1) < 1.0) return x;
    // Rejected: draw again.
    const uint64_t bits = NextU64();
    layer = static_cast<int>(bits & 127);
    u = static_cast<double>(bits >> 11) * 0x1.0p-52 - 1.0;
    if (std::fabs(u) < zig_->r[layer]) return u * zig_->x[layer];
  }
}

}  // namespace dtd3::env
