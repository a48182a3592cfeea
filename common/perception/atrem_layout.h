// ATREM's flat parameter layout without LibTorch (in dtd3_perception): the
// name and shape of every parameter of the network (atrem.h), in the flat
// vector's order, and what follows from them: the count, the names and the
// layout hash. The LibTorch AtremPredictor (atrem.cc, which checks its
// module's named_parameters() against this list when it is built), the
// torch-free one (atrem_lean.cc) and AtremInference all use these, so a
// flat vector one writes loads into the others.
//
// Order: gate [E] (the root module's own parameter), embed_fc1.weight
// [d, 6], embed_fc1.bias [d], embed_norm.weight [d], embed_norm.bias [d],
// embed_fc2.weight [d, d], embed_fc2.bias [d], then for the LSTM's forward
// direction and "_reverse": lstm.weight_ih_l0 [4H, d], lstm.weight_hh_l0
// [4H, H], lstm.bias_ih_l0 [4H], lstm.bias_hh_l0 [4H]; attn_in_proj.weight
// [3E, E], attn_in_proj.bias [3E], attn_out_proj.weight [E, E],
// attn_out_proj.bias [E], head_fc1.weight [d, E], head_fc1.bias [d],
// head_fc2.weight [3, d], head_fc2.bias [3].
#ifndef DTD3_COMMON_PERCEPTION_ATREM_LAYOUT_H_
#define DTD3_COMMON_PERCEPTION_ATREM_LAYOUT_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/perception/atrem_input.h"
#include "common/util/parameter_layout.h"

namespace dtd3::perception {

// The list above. A bad shape is a DTD3_CHECK (AtremShape::Check), as for
// the functions below.
std::vector<util::ParameterShape> AtremParameterShapes(const AtremShape& shape);

// The floats of the flat vector (computed from the sizes, no allocation).
size_t AtremParameterCount(const AtremShape& shape);

// AtremPredictor::ParameterNames: the names of the list above.
std::vector<std::string> AtremParameterNames(const AtremShape& shape);

// FNV-1a 64 over "atrem:v1;T=<T>;d=<d>;lstm=<H>;heads=<heads>;h=<h>;dt=<dt>;
// scales=<position>,<velocity>,<accel>,<displacement>;" (std::to_string
// of each; confidence_sigma_ref_m is not part of the layout) followed by
// "<name>:<d0>x<d1>;" for every parameter: the string every build before
// this file hashed.
uint64_t AtremLayoutHash(const AtremShape& shape);

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_ATREM_LAYOUT_H_
