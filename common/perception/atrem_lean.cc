// atrem.h without LibTorch (library dtd3_atrem_lean, for a lean actor): the
// weights are the flat vector itself (atrem_layout.h's order), and Forward
// runs AtremInference over them, as the LibTorch build's Forward does; the
// count, names and layout hash come from atrem_layout.h, as there. There is
// no torch module, so TorchForward is unavailable (a DTD3_CHECK) and there is
// no AtremTrainer (atrem_trainer.h is LibTorch-only; the actor only loads
// the learner's weights).
//
// As in atrem.cc, the AtremInference is built on the first Forward and
// refreshed on the first Forward after the weights changed
// (inference_dirty), so LoadFlatParameters stays a copy and a Forward after
// warm-up allocates nothing.
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/perception/atrem.h"
#include "common/perception/atrem_inference.h"
#include "common/perception/atrem_layout.h"
#include "common/util/check.h"
#include "common/util/parameter_layout.h"

namespace dtd3::perception {
namespace {

// The initial weights, with PyTorch's default initialisation per kind of
// parameter and atrem.cc's adjustments (ResetParameters there): Linear
// weights and biases U(+-1/sqrt(fan_in)), the last head layer's weight
// scaled by 0.1 and its bias 0 (a new network predicts about constant
// velocity with sigma about S_d), LayerNorm weight 1 and bias 0, every LSTM
// parameter U(+-1/sqrt(H)), the gate 0. The distributions are torch's; the
// draws are not (a private mt19937_64 seeded with `seed` instead of torch's
// generator), so a seed gives other initial weights than the LibTorch
// build's. Actors replace them with the learner's (or a model directory's).
std::vector<float> InitialParameters(const AtremShape& shape, uint64_t seed) {
  util::SymmetricUniform uniform(seed);
  const double lstm_bound = 1.0 / std::sqrt(static_cast<double>(shape.lstm_hidden));
  std::vector<float> flat;
  flat.reserve(AtremParameterCount(shape));
  double linear_bound = 0.0;  // the last Linear weight's, for its bias
  for (const util::ParameterShape& p : AtremParameterShapes(shape)) {
    const bool weight = p.name.size() > 7 && p.name.compare(p.name.size() - 7, 7, ".weight") == 0;
    const bool lstm = p.name.rfind("lstm.", 0) == 0;
    const bool norm = p.name.rfind("embed_norm.", 0) == 0;
    if (weight && !lstm && !norm) linear_bound = 1.0 / std::sqrt(static_cast<double>(p.dims[1]));
    for (size_t i = 0; i < p.numel(); ++i) {
      float v = 0.0f;  // the gate, the LayerNorm bias, head_fc2.bias
      if (lstm) {
        v = uniform(lstm_bound);
      } else if (norm) {
        v = weight ? 1.0f : 0.0f;
      } else if (p.name == "head_fc2.weight") {
        v = 0.1f * uniform(linear_bound);
      } else if (p.name != "gate" && p.name != "head_fc2.bias") {
        v = uniform(linear_bound);
      }
      flat.push_back(v);
    }
  }
  return flat;
}

}  // namespace

struct AtremPredictor::Impl {
  Impl(const AtremShape& s, uint64_t seed) : shape((s.Check(), s)), flat(InitialParameters(s, seed)) {}
  // The fast path on `flat`, rebuilt on the first Forward after it changed.
  AtremInference& Inference() {
    if (inference_dirty) {
      AtremInference::LoadOrBuild(shape, flat, &inference);
      inference_dirty = false;
    }
    return *inference;
  }
  AtremShape shape;
  std::vector<float> flat;  // the weights, atrem_layout.h's order
  std::unique_ptr<AtremInference> inference;
  bool inference_dirty = true;  // set by every change of flat
};

AtremPredictor::AtremPredictor(const AtremShape& shape, uint64_t seed) : impl_(std::make_unique<Impl>(shape, seed)) {}
AtremPredictor::~AtremPredictor() = default;
AtremPredictor::AtremPredictor(AtremPredictor&&) noexcept = default;
AtremPredictor& AtremPredictor::operator=(AtremPredictor&&) noexcept = default;

void AtremPredictor::Forward(const float* inputs, int n, const AtremOutputs& out) {
  if (n == 0) return;  // before the first build, as in atrem.cc; AtremInference checks the rest
  impl_->Inference().Forward(inputs, n, out);
}

void AtremPredictor::TorchForward(const float*, int, const AtremOutputs&) {
  DTD3_CHECK(false) << "AtremPredictor::TorchForward needs the LibTorch build (dtd3_atrem); this is dtd3_atrem_lean, "
                       "whose Forward runs AtremInference";
}

std::vector<float> AtremPredictor::FlatParameters() const { return impl_->flat; }

void AtremPredictor::FlatParametersInto(std::vector<float>* out) const {
  *out = impl_->flat;  // reuses out's storage when its capacity suffices
}

void AtremPredictor::LoadFlatParameters(const float* flat, size_t n) {
  DTD3_CHECK(n == num_parameters()) << "ATREM flat parameter vector has " + std::to_string(n) +
                                           " floats, the network needs " + std::to_string(num_parameters());
  std::memcpy(impl_->flat.data(), flat, n * sizeof(float));
  impl_->inference_dirty = true;
}

size_t AtremPredictor::num_parameters() const { return impl_->flat.size(); }
uint64_t AtremPredictor::LayoutHash() const { return AtremLayoutHash(impl_->shape); }
std::vector<std::string> AtremPredictor::ParameterNames() const { return AtremParameterNames(impl_->shape); }
const AtremShape& AtremPredictor::shape() const { return impl_->shape; }

}  // namespace dtd3::perception
