// ParameterShape: one parameter tensor of a network's flat vector, by name
// and shape, as the torch-free layouts (common/nn/policy_layout.h,
// common/perception/atrem_layout.h) list them. Both the LibTorch and the
// torch-free implementations compute their counts, names and layout hashes
// from these lists, so the two cannot drift apart; the tests compare the
// lists with the torch modules' named_parameters().
#ifndef DTD3_COMMON_UTIL_PARAMETER_LAYOUT_H_
#define DTD3_COMMON_UTIL_PARAMETER_LAYOUT_H_

#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace dtd3::util {

struct ParameterShape {
  std::string name;           // the torch module's parameter name, e.g. "fc1.weight"
  std::vector<int64_t> dims;  // e.g. {out, in} for a Linear weight (row-major)

  size_t numel() const {
    size_t n = 1;
    for (int64_t d : dims) n *= static_cast<size_t>(d);
    return n;
  }
  bool operator==(const ParameterShape& other) const { return name == other.name && dims == other.dims; }
};

inline size_t CountParameters(const std::vector<ParameterShape>& params) {
  size_t n = 0;
  for (const ParameterShape& p : params) n += p.numel();
  return n;
}

// Appends "<name>:<d0>x<d1>;" for every parameter: the part of a layout
// hash's string that covers names, order and shapes.
inline void AppendParameterShapes(const std::vector<ParameterShape>& params, std::string* layout) {
  for (const ParameterShape& p : params) {
    *layout += p.name + ":";
    for (size_t d = 0; d < p.dims.size(); ++d) *layout += (d ? "x" : "") + std::to_string(p.dims[d]);
    *layout += ";";
  }
}

// U(-bound, bound) draws for the torch-free builds' initial weights (the
// distributions of PyTorch's default init; not its draws): a private
// mt19937_64 seeded with `seed`, 53-bit uniforms.
class SymmetricUniform {
 public:
  explicit SymmetricUniform(uint64_t seed) : rng_(seed) {}
  float operator()(double bound) {
    const double u = static_cast<double>(rng_() >> 11) * 0x1.0p-53;  // [0, 1)
    return static_cast<float>((2.0 * u - 1.0) * bound);
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_PARAMETER_LAYOUT_H_
