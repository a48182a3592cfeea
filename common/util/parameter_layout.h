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

}  // namespace dtd3::util

#endif  // DTD3_COMMON_UTIL_PARAMETER_LAYOUT_H_
