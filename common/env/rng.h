// Rng: the simulator's random numbers. xoshiro256** (Blackman & Vigna 2018)
// seeded through splitmix64, with uniform, normal (ziggurat, Doornik 2005)
// and exponential draws written out here, so one seed gives the same numbers
// bit for bit with any C++ standard library (only <cmath> is used).
//
// Cost: NextU64 and Uniform are a few cycles; Normal takes one 64-bit draw
// about 99% of the time. Not thread-safe; one instance per user.
#ifndef DTD3_COMMON_ENV_RNG_H_
#define DTD3_COMMON_ENV_RNG_H_

#include <cmath>
#include <cstdint>

namespace dtd3::env {

// splitmix64 finalizer: a bijective 64-bit mix.
inline uint64_t Mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Tables of the 128-layer normal ziggurat, built once per process.
struct ZigguratTables {
  double x[129];  // layer widths, x[0] the base's virtual width, x[128] = 0
  double r[128];  // x[i + 1] / x[i]: fast-accept ratio of layer i
};
const ZigguratTables& GetZigguratTables();

class Rng {
 public:
  Rng() : Rng(0) {}
  explicit Rng(uint64_t seed) : zig_(&GetZigguratTables()) { Seed(seed); }

  void Seed(uint64_t seed) {
    uint64_t z = seed;
    for (uint64_t& s : s_) {
      z += 0x9E3779B97F4A7C15ULL;
      s = Mix64(z);
    }
  }

  uint64_t NextU64() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1), 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  // Uniform in (0, 1): safe to take the log of.
  double UniformOpen() { return (static_cast<double>(NextU64() >> 11) + 0.5) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  // Standard normal.
  double Normal() {
    const uint64_t bits = NextU64();
    const int layer = static_cast<int>(bits & 127);
    const double u = static_cast<double>(bits >> 11) * 0x1.0p-52 - 1.0;  // [-1, 1)
    if (std::fabs(u) < zig_->r[layer]) return u * zig_->x[layer];
    return NormalSlow(layer, u);
  }

  // Exponential with the given mean (one log).
  double Exponential(double mean) { return -mean * std::log(UniformOpen()); }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  double NormalSlow(int layer, double u);

  const ZigguratTables* zig_;
  uint64_t s_[4];
};

}  // namespace dtd3::env

#endif  // DTD3_COMMON_ENV_RNG_H_
