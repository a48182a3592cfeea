// Implements atrem.h and atrem_trainer.h: the only LibTorch translation unit
// of common/perception (each one costs about a minute to build). The
// torch-free build of atrem.h is atrem_lean.cc; both take the layout from
// atrem_layout.h.
#include "common/perception/atrem.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "common/env/rng.h"
#include "common/perception/atrem_inference.h"
#include "common/perception/atrem_layout.h"
#include "common/perception/atrem_trainer.h"
#include "common/util/check.h"

namespace dtd3::perception {
namespace {

// x [N, T, 6] -> [N, 3]: the displacement / S_d (constant-velocity skip
// included) and the clamped log-variance s, both in normalised units.
class AtremNetImpl : public torch::nn::Module {
 public:
  explicit AtremNetImpl(const AtremShape& s)
      : heads_(s.attention_heads),
        width_(s.attention_width()),
        // v_T is stored / kAtremVelocityScaleMps; the skip v_T h dt / S_d.
        skip_scale_(kAtremVelocityScaleMps * s.horizon_s() / kAtremDisplacementScaleM) {
    const int d = s.embed_width, e = s.attention_width();
    embed_fc1 = register_module("embed_fc1", torch::nn::Linear(kAtremStepFeatures, d));
    embed_norm = register_module("embed_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({d})));
    embed_fc2 = register_module("embed_fc2", torch::nn::Linear(d, d));
    lstm = register_module(
        "lstm", torch::nn::LSTM(torch::nn::LSTMOptions(d, s.lstm_hidden).batch_first(true).bidirectional(true)));
    attn_in_proj = register_module("attn_in_proj", torch::nn::Linear(e, 3 * e));
    attn_out_proj = register_module("attn_out_proj", torch::nn::Linear(e, e));
    gate = register_parameter("gate", torch::zeros({e}));
    head_fc1 = register_module("head_fc1", torch::nn::Linear(e, d));
    head_fc2 = register_module("head_fc2", torch::nn::Linear(d, 3));
  }

  torch::Tensor forward(const torch::Tensor& x) {
    const int64_t n = x.size(0), t = x.size(1), dh = width_ / heads_;
    torch::Tensor z = embed_fc2(torch::gelu(embed_norm(embed_fc1(x))));
    torch::Tensor h = std::get<0>(lstm(z));  // [N, T, E]
    // Multi-head self-attention, heads folded into the batch.
    const torch::Tensor qkv = attn_in_proj(h).view({n, t, 3, heads_, dh}).permute({2, 0, 3, 1, 4});  // [3,N,H,T,dh]
    const torch::Tensor w = torch::softmax(torch::matmul(qkv[0], qkv[1].transpose(-2, -1)) / std::sqrt(double(dh)), -1);
    const torch::Tensor o = torch::matmul(w, qkv[2]).permute({0, 2, 1, 3}).reshape({n, t, width_});  // [N, T, E]
    // out_proj is affine, so mean_t(A) = out_proj(mean_t(o)) exactly; only
    // the two rows the gate reads go through it.
    const torch::Tensor a = attn_out_proj(torch::stack({o.mean(1), o.select(1, t - 1)}, 1));  // [N, 2, E]
    const torch::Tensor g = torch::sigmoid(gate);
    const torch::Tensor f = g * a.select(1, 0) + (1 - g) * a.select(1, 1);
    const torch::Tensor out = head_fc2(torch::gelu(head_fc1(f)));  // [N, 3]
    const torch::Tensor skip = x.select(1, t - 1).narrow(1, 2, 2) * skip_scale_;
    return torch::cat({out.narrow(1, 0, 2) + skip,
                       out.narrow(1, 2, 1).clamp(AtremPredictor::kMinLogVar, AtremPredictor::kMaxLogVar)},
                      1);
  }

  torch::nn::Linear embed_fc1{nullptr}, embed_fc2{nullptr}, attn_in_proj{nullptr}, attn_out_proj{nullptr},
      head_fc1{nullptr}, head_fc2{nullptr};
  torch::nn::LayerNorm embed_norm{nullptr};
  torch::nn::LSTM lstm{nullptr};
  torch::Tensor gate;

 private:
  int64_t heads_, width_;
  double skip_scale_;
};
TORCH_MODULE(AtremNet);

// PyTorch's default initialisations, drawn from `generator` instead of the
// global one; the last head layer is scaled down so that a new network
// predicts about constant velocity with sigma about S_d.
void ResetParameters(AtremNetImpl& net, int lstm_hidden, at::Generator& generator) {
  torch::NoGradGuard no_grad;
  for (torch::nn::Linear* fc : {&net.embed_fc1, &net.embed_fc2, &net.attn_in_proj, &net.attn_out_proj, &net.head_fc1,
                                &net.head_fc2}) {
    const double bound = 1.0 / std::sqrt(static_cast<double>((*fc)->weight.size(1)));
    (*fc)->weight.uniform_(-bound, bound, generator);
    (*fc)->bias.uniform_(-bound, bound, generator);
  }
  net.head_fc2->weight.mul_(0.1);
  net.head_fc2->bias.zero_();
  net.embed_norm->weight.fill_(1.0);
  net.embed_norm->bias.zero_();
  const double bound = 1.0 / std::sqrt(static_cast<double>(lstm_hidden));
  for (auto& p : net.lstm->parameters()) p.uniform_(-bound, bound, generator);
  net.gate.zero_();
}

}  // namespace

// ------------------------------------------------------------- atrem.h

struct AtremPredictor::Impl {
  Impl(const AtremShape& s, uint64_t seed) : shape((s.Check(), s)), net(s), num_parameters(AtremParameterCount(s)) {
    // Counts, names and the layout hash come from atrem_layout.h (shared
    // with the torch-free build), so the module must hold exactly that list.
    const std::vector<util::ParameterShape> layout = AtremParameterShapes(s);
    const auto named = net->named_parameters();
    DTD3_CHECK(named.size() == layout.size()) << "ATREM module has " + std::to_string(named.size()) +
                                                     " parameters, atrem_layout.h lists " +
                                                     std::to_string(layout.size());
    for (size_t i = 0; i < layout.size(); ++i) {
      DTD3_CHECK(named[i].key() == layout[i].name && named[i].value().sizes().vec() == layout[i].dims)
          << "ATREM module parameter " + named[i].key() + " differs from atrem_layout.h's " + layout[i].name;
    }
    at::Generator generator = at::make_generator<at::CPUGeneratorImpl>(seed);
    ResetParameters(*net, s.lstm_hidden, generator);
    net->eval();
  }
  // The fast path's weights, copied from `net` on the first Forward after
  // they changed (inference_dirty).
  AtremInference& Inference() {
    if (inference_dirty) {
      flat.resize(num_parameters);
      CopyParameters(flat.data());
      AtremInference::LoadOrBuild(shape, flat, &inference);
      inference_dirty = false;
    }
    return *inference;
  }
  void CopyParameters(float* out) const {
    for (const auto& p : net->parameters()) {
      const torch::Tensor c = p.detach().contiguous();
      std::memcpy(out, c.data_ptr<float>(), sizeof(float) * static_cast<size_t>(c.numel()));
      out += c.numel();
    }
  }
  AtremShape shape;
  AtremNet net;
  size_t num_parameters;
  std::unique_ptr<AtremInference> inference;
  bool inference_dirty = true;  // set by every change of net's parameters
  std::vector<float> flat;      // Inference's gather buffer
};

AtremPredictor::AtremPredictor(const AtremShape& shape, uint64_t seed) : impl_(std::make_unique<Impl>(shape, seed)) {}
AtremPredictor::~AtremPredictor() = default;
AtremPredictor::AtremPredictor(AtremPredictor&&) noexcept = default;
AtremPredictor& AtremPredictor::operator=(AtremPredictor&&) noexcept = default;

void AtremPredictor::Forward(const float* inputs, int n, const AtremOutputs& out) {
  DTD3_CHECK(n >= 0) << "AtremPredictor::Forward n (" + std::to_string(n) + ") must be >= 0";
  if (n == 0) return;
  DTD3_CHECK(inputs && out.displacement_m && out.sigma_m && out.confidence)
      << "AtremPredictor::Forward: inputs and every output pointer must be non-null";
  impl_->Inference().Forward(inputs, n, out);
}

void AtremPredictor::TorchForward(const float* inputs, int n, const AtremOutputs& out) {
  DTD3_CHECK(n >= 0) << "AtremPredictor::TorchForward n (" + std::to_string(n) + ") must be >= 0";
  if (n == 0) return;
  DTD3_CHECK(inputs && out.displacement_m && out.sigma_m && out.confidence)
      << "AtremPredictor::TorchForward: inputs and every output pointer must be non-null";
  c10::InferenceMode inference;
  const AtremShape& s = impl_->shape;
  const torch::Tensor x =
      torch::from_blob(const_cast<float*>(inputs), {n, s.history_steps, kAtremStepFeatures}, torch::kFloat32);
  const torch::Tensor y = impl_->net->forward(x).contiguous();
  const float* r = y.data_ptr<float>();
  for (int i = 0; i < n; ++i, r += 3) {
    out.displacement_m[2 * i] = static_cast<float>(r[0] * kAtremDisplacementScaleM);
    out.displacement_m[2 * i + 1] = static_cast<float>(r[1] * kAtremDisplacementScaleM);
    const double sigma = kAtremDisplacementScaleM * std::exp(0.5 * r[2]);
    out.sigma_m[i] = static_cast<float>(sigma);
    out.confidence[i] = static_cast<float>(std::exp(-sigma / s.confidence_sigma_ref_m));
  }
}

std::vector<float> AtremPredictor::FlatParameters() const {
  std::vector<float> flat;
  FlatParametersInto(&flat);
  return flat;
}

void AtremPredictor::FlatParametersInto(std::vector<float>* out) const {
  out->resize(num_parameters());
  impl_->CopyParameters(out->data());
}

void AtremPredictor::LoadFlatParameters(const float* flat, size_t n) {
  DTD3_CHECK(n == num_parameters()) << "ATREM flat parameter vector has " + std::to_string(n) +
                                           " floats, the network needs " + std::to_string(num_parameters());
  torch::NoGradGuard no_grad;
  for (auto& p : impl_->net->parameters()) {
    p.copy_(torch::from_blob(const_cast<float*>(flat), p.sizes(), torch::kFloat32));
    flat += p.numel();
  }
  impl_->inference_dirty = true;
}

size_t AtremPredictor::num_parameters() const { return impl_->num_parameters; }
uint64_t AtremPredictor::LayoutHash() const { return AtremLayoutHash(impl_->shape); }
std::vector<std::string> AtremPredictor::ParameterNames() const { return AtremParameterNames(impl_->shape); }
const AtremShape& AtremPredictor::shape() const { return impl_->shape; }

// ----------------------------------------------------- atrem_trainer.h

struct AtremTrainer::Impl {
  Impl(AtremPredictor* p, double lr, uint64_t seed)
      : predictor(p), optimizer(p->impl_->net->parameters(), torch::optim::AdamOptions(lr)), rng(seed) {}
  AtremPredictor* predictor;
  torch::optim::Adam optimizer;
  env::Rng rng;
  std::vector<float> batch_inputs, batch_targets;  // StepOnSample's gather buffers
};

AtremTrainer::AtremTrainer(AtremPredictor* predictor, double learning_rate, uint64_t seed) {
  DTD3_CHECK(predictor != nullptr) << "AtremTrainer: predictor must be non-null";
  DTD3_CHECK(std::isfinite(learning_rate) && learning_rate > 0)
      << "AtremTrainer learning_rate (" + std::to_string(learning_rate) + ") must be > 0";
  impl_ = std::make_unique<Impl>(predictor, learning_rate, seed);
}
AtremTrainer::~AtremTrainer() = default;

double AtremTrainer::Step(const float* inputs, const float* targets_m, int n) {
  DTD3_CHECK(n >= 1) << "AtremTrainer::Step n (" + std::to_string(n) + ") must be >= 1";
  DTD3_CHECK(inputs && targets_m) << "AtremTrainer::Step: inputs and targets must be non-null";
  AtremNet& net = impl_->predictor->impl_->net;
  const AtremShape& s = impl_->predictor->shape();
  net->train();
  const torch::Tensor x =
      torch::from_blob(const_cast<float*>(inputs), {n, s.history_steps, kAtremStepFeatures}, torch::kFloat32);
  const torch::Tensor y = torch::from_blob(const_cast<float*>(targets_m), {n, 2}, torch::kFloat32) /
                          kAtremDisplacementScaleM;
  const torch::Tensor out = net->forward(x);
  const torch::Tensor log_var = out.select(1, 2);
  const torch::Tensor loss =
      (log_var + (y - out.narrow(1, 0, 2)).pow(2).sum(1) / (2.0 * torch::exp(log_var))).mean();
  impl_->optimizer.zero_grad();
  loss.backward();
  torch::nn::utils::clip_grad_norm_(net->parameters(), kClipNorm);
  impl_->optimizer.step();
  impl_->predictor->impl_->inference_dirty = true;
  net->eval();
  ++steps_;
  return loss.item<double>();
}

double AtremTrainer::StepOnSample(const AtremDataset& data, int batch) {
  DTD3_CHECK(batch >= 1 && data.size() >= 1) << "AtremTrainer::StepOnSample batch (" + std::to_string(batch) +
                                                    ") and data size (" + std::to_string(data.size()) +
                                                    ") must be >= 1";
  const int f = impl_->predictor->shape().input_floats();
  DTD3_CHECK(data.input_floats == f) << "AtremTrainer::StepOnSample data input_floats (" +
                                            std::to_string(data.input_floats) + ") must equal the predictor's (" +
                                            std::to_string(f) + ")";
  impl_->batch_inputs.resize(static_cast<size_t>(batch) * f);
  impl_->batch_targets.resize(2 * static_cast<size_t>(batch));
  for (int b = 0; b < batch; ++b) {
    const int i = static_cast<int>(impl_->rng.NextU64() % static_cast<uint64_t>(data.size()));
    std::memcpy(&impl_->batch_inputs[static_cast<size_t>(b) * f], &data.inputs[static_cast<size_t>(i) * f],
                sizeof(float) * f);
    impl_->batch_targets[2 * b] = data.target_m[2 * i];
    impl_->batch_targets[2 * b + 1] = data.target_m[2 * i + 1];
  }
  return Step(impl_->batch_inputs.data(), impl_->batch_targets.data(), batch);
}

}  // namespace dtd3::perception
