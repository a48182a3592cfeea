// Implements atrem_inference.h. The buffers for n tracks are time-major:
// row r = t n + i for step t of track i, so that one step of every track is
// a contiguous block (the recurrent GEMM reads and writes it in place):
//   steps_   [Tn, 6]    the inputs, reordered
//   embed_   [Tn, d]    fc1, then LayerNorm + GELU in place
//   z_       [Tn, d]    embedding output
//   gates_   [Tn, 8H]   z W_ih^T + b_ih + b_hh, forward gates then reverse;
//                       the recurrent product is added into it step by step
//   hidden_  [Tn, E]    BiLSTM output, forward half then reverse half
//   cell_    [n, H]     the running cell state of one direction
//   qkv_     [3E, Tn]   attention q, k, v, feature-major (transposed), so
//                       that the attention kernel vectorises over tracks
//   scores_  AttentionPool's scratch (atrem_kernels.h)
//   pooled_  [E, 2n]    columns: mean_t(o) of every track, then o_T
//   attended_[2n, E]    out_proj of pooled_^T
//   fused_   [n, E], head_ [n, d], y_ [n, 3]
#include "common/perception/atrem_inference.h"

#include <cblas.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "common/perception/atrem_kernels.h"
#include "common/perception/atrem_layout.h"
#include "common/util/check.h"

namespace dtd3::perception {
namespace {

using ArrayMap = Eigen::Map<Eigen::ArrayXf>;
using ConstArrayMap = Eigen::Map<const Eigen::ArrayXf>;

constexpr float kLayerNormEps = 1e-5f;  // torch::nn::LayerNorm's default

// c [m, n] (row stride ldc) += a [m, k] (row stride lda) x w^T, w [n, k]
// row-major (a Linear's weight).
void AddProduct(int m, int n, int k, const float* a, int lda, const float* w, float* c, int ldc) {
  cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, m, n, k, 1.0f, a, lda, w, k, 1.0f, c, ldc);
}

// Every one of `rows` rows of c (width `width`, contiguous) = bias.
void FillRows(float* c, int rows, const std::vector<float>& bias) {
  const size_t width = bias.size();
  for (int r = 0; r < rows; ++r) std::memcpy(c + r * width, bias.data(), sizeof(float) * width);
}

float Sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

// Reads consecutive tensors of the flat vector.
class FlatReader {
 public:
  explicit FlatReader(const float* p) : p_(p) {}
  void Into(std::vector<float>* dst) {
    std::memcpy(dst->data(), p_, sizeof(float) * dst->size());
    p_ += dst->size();
  }
  const float* Take(size_t count) {
    const float* p = p_;
    p_ += count;
    return p;
  }

 private:
  const float* p_;
};

}  // namespace

std::vector<std::pair<std::string, size_t>> AtremInference::ParameterLayout(const AtremShape& shape) {
  std::vector<std::pair<std::string, size_t>> layout;
  for (util::ParameterShape& p : AtremParameterShapes(shape)) layout.emplace_back(std::move(p.name), p.numel());
  return layout;
}

size_t AtremInference::NumParameters(const AtremShape& shape) { return AtremParameterCount(shape); }

AtremInference& AtremInference::LoadOrBuild(const AtremShape& shape, const std::vector<float>& flat,
                                            std::unique_ptr<AtremInference>* inference) {
  if (*inference) {
    (*inference)->LoadFlatParameters(flat.data(), flat.size());
  } else {
    *inference = std::make_unique<AtremInference>(shape, flat);
  }
  return **inference;
}

double AtremInference::FlopsPerTrack(const AtremShape& s) {
  const double t = s.history_steps, d = s.embed_width, h = s.lstm_hidden, e = s.attention_width();
  return 2 * t * (kAtremStepFeatures * d + d * d) + 2 * t * 2 * (4 * h * d + 4 * h * h) + 2 * t * 3 * e * e +
         (2 * t * t * e + 2 * 2 * t * e) + 2 * 2 * e * e + 2 * (e * d + 3 * d);
}

AtremInference::AtremInference(const AtremShape& shape, const float* flat, size_t n)
    : shape_((shape.Check(), shape)),
      t_(shape.history_steps),
      d_(shape.embed_width),
      h_(shape.lstm_hidden),
      e_(shape.attention_width()),
      heads_(shape.attention_heads),
      dh_(shape.attention_width() / shape.attention_heads),
      skip_scale_(kAtremVelocityScaleMps * shape.horizon_s() / kAtremDisplacementScaleM) {
  const size_t d = d_, h = h_, e = e_;
  gate_.resize(e);
  w1_.resize(d * kAtremStepFeatures);
  b1_.resize(d);
  ln_w_.resize(d);
  ln_b_.resize(d);
  w2_.resize(d * d);
  b2_.resize(d);
  w_ih_.resize(8 * h * d);
  b_gates_.resize(8 * h);
  for (auto& w : w_hh_) w.resize(4 * h * h);
  w_in_.resize(3 * e * e);
  b_in_.resize(3 * e);
  w_out_.resize(e * e);
  b_out_.resize(e);
  w3_.resize(d * e);
  b3_.resize(d);
  w4_.resize(3 * d);
  b4_.resize(3);
  LoadFlatParameters(flat, n);
}

void AtremInference::LoadFlatParameters(const float* flat, size_t n) {
  DTD3_CHECK(n == NumParameters(shape_) && flat != nullptr) << "AtremInference: flat parameter vector has " +
                                                                   std::to_string(n) + " floats, the network needs " +
                                                                   std::to_string(NumParameters(shape_));
  const size_t h4 = 4 * static_cast<size_t>(h_);
  FlatReader r(flat);
  r.Into(&gate_);
  for (float& g : gate_) g = Sigmoid(g);
  r.Into(&w1_);
  r.Into(&b1_);
  r.Into(&ln_w_);
  r.Into(&ln_b_);
  r.Into(&w2_);
  r.Into(&b2_);
  for (int dir = 0; dir < 2; ++dir) {
    const float* w_ih = r.Take(h4 * d_);
    std::memcpy(w_ih_.data() + dir * h4 * d_, w_ih, sizeof(float) * h4 * d_);
    r.Into(&w_hh_[dir]);
    const float* b_ih = r.Take(h4);
    const float* b_hh = r.Take(h4);
    for (size_t j = 0; j < h4; ++j) b_gates_[dir * h4 + j] = b_ih[j] + b_hh[j];
  }
  r.Into(&w_in_);
  r.Into(&b_in_);
  r.Into(&w_out_);
  r.Into(&b_out_);
  r.Into(&w3_);
  r.Into(&b3_);
  r.Into(&w4_);
  r.Into(&b4_);
}

void AtremInference::Reserve(int n) {
  n = std::min(n, kBlockTracks);
  if (n <= capacity_) return;
  const size_t rows = static_cast<size_t>(n) * t_;
  steps_.resize(rows * kAtremStepFeatures);
  embed_.resize(rows * d_);
  z_.resize(rows * d_);
  gates_.resize(rows * 8 * h_);
  hidden_.resize(rows * e_);
  cell_.resize(static_cast<size_t>(n) * h_);
  qkv_.resize(rows * 3 * e_);
  pooled_.resize(2 * static_cast<size_t>(n) * e_);
  attended_.resize(2 * static_cast<size_t>(n) * e_);
  fused_.resize(static_cast<size_t>(n) * e_);
  head_.resize(static_cast<size_t>(n) * d_);
  y_.resize(3 * static_cast<size_t>(n));
  scores_.resize(atrem_kernels::AttentionScratchFloats(n, t_));
  capacity_ = n;
}

void AtremInference::Forward(const float* inputs, int n, const AtremOutputs& out) {
  DTD3_CHECK(n >= 0) << "AtremInference::Forward n (" + std::to_string(n) + ") must be >= 0";
  if (n == 0) return;
  DTD3_CHECK(inputs && out.displacement_m && out.sigma_m && out.confidence)
      << "AtremInference::Forward: inputs and every output pointer must be non-null";
  Reserve(n);
  for (int first = 0; first < n; first += kBlockTracks) {
    const size_t at = static_cast<size_t>(first);
    ForwardBlock(inputs + at * shape_.input_floats(), std::min(kBlockTracks, n - first),
                 {out.displacement_m + 2 * at, out.sigma_m + at, out.confidence + at});
  }
}

void AtremInference::ForwardBlock(const float* inputs, int n, const AtremOutputs& out) {
  const int t = t_, d = d_, h = h_, e = e_, h4 = 4 * h_, h8 = 8 * h_, nt = n * t_;
  constexpr int f = kAtremStepFeatures;
  for (int i = 0; i < n; ++i) {
    for (int ts = 0; ts < t; ++ts) {
      std::memcpy(&steps_[(static_cast<size_t>(ts) * n + i) * f], inputs + (static_cast<size_t>(i) * t + ts) * f,
                  sizeof(float) * f);
    }
  }

  // Embedding: Linear, LayerNorm (biased variance), GELU, Linear.
  FillRows(embed_.data(), nt, b1_);
  AddProduct(nt, d, f, steps_.data(), f, w1_.data(), embed_.data(), d);
  const ConstArrayMap ln_w(ln_w_.data(), d), ln_b(ln_b_.data(), d);
  for (int r = 0; r < nt; ++r) {
    ArrayMap x(embed_.data() + static_cast<size_t>(r) * d, d);
    const float mean = x.mean();
    const float var = (x - mean).square().mean();
    x = (x - mean) * (1.0f / std::sqrt(var + kLayerNormEps)) * ln_w + ln_b;
  }
  atrem_kernels::GeluInPlace(embed_.data(), nt * d);
  FillRows(z_.data(), nt, b2_);
  AddProduct(nt, d, d, embed_.data(), d, w2_.data(), z_.data(), d);

  // BiLSTM: both directions' input projections for every step at once.
  FillRows(gates_.data(), nt, b_gates_);
  AddProduct(nt, h8, d, z_.data(), d, w_ih_.data(), gates_.data(), h8);
  for (int dir = 0; dir < 2; ++dir) {
    for (int step = 0; step < t; ++step) {
      const int ts = dir == 0 ? step : t - 1 - step;
      float* g = gates_.data() + static_cast<size_t>(ts) * n * h8 + dir * h4;
      if (step > 0) {
        const int prev = dir == 0 ? ts - 1 : ts + 1;
        AddProduct(n, h4, h, hidden_.data() + static_cast<size_t>(prev) * n * e + dir * h, e, w_hh_[dir].data(), g,
                   h8);
      }
      atrem_kernels::LstmCell(n, h, g, h8, cell_.data(), hidden_.data() + static_cast<size_t>(ts) * n * e + dir * h, e,
                              step == 0);
    }
  }

  // Self-attention: qkv^T [3E, Tn] = W_in hidden^T + b_in, then per track
  // and head softmax(q k^T / sqrt(dh)); only the temporal mean of its output
  // and its last row are needed (mean_t(P V) = (mean_t P) V).
  for (int r = 0; r < 3 * e; ++r) std::fill_n(qkv_.data() + static_cast<size_t>(r) * nt, nt, b_in_[r]);
  cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, 3 * e, nt, e, 1.0f, w_in_.data(), e, hidden_.data(), e, 1.0f,
              qkv_.data(), nt);
  atrem_kernels::AttentionPool(n, t, e, heads_, qkv_.data(), pooled_.data(), scores_.data());
  // attended [2n, E] = pooled^T W_out^T + b_out: rows 0..n-1 the means, n..2n-1 the last steps.
  FillRows(attended_.data(), 2 * n, b_out_);
  cblas_sgemm(CblasRowMajor, CblasTrans, CblasTrans, 2 * n, e, e, 1.0f, pooled_.data(), 2 * n, w_out_.data(), e, 1.0f,
              attended_.data(), e);

  // Gate, head MLP.
  const ConstArrayMap g(gate_.data(), e);
  for (int i = 0; i < n; ++i) {
    const ConstArrayMap a_mean(attended_.data() + static_cast<size_t>(i) * e, e);
    const ConstArrayMap a_last(attended_.data() + static_cast<size_t>(n + i) * e, e);
    ArrayMap(fused_.data() + static_cast<size_t>(i) * e, e) = g * a_mean + (1.0f - g) * a_last;
  }
  FillRows(head_.data(), n, b3_);
  AddProduct(n, d, e, fused_.data(), e, w3_.data(), head_.data(), d);
  atrem_kernels::GeluInPlace(head_.data(), n * d);
  FillRows(y_.data(), n, b4_);
  AddProduct(n, 3, d, head_.data(), d, w4_.data(), y_.data(), 3);

  // Constant-velocity skip, log-variance clamp, metres (as AtremPredictor).
  const float skip = static_cast<float>(skip_scale_);
  const float min_log_var = static_cast<float>(AtremPredictor::kMinLogVar);
  const float max_log_var = static_cast<float>(AtremPredictor::kMaxLogVar);
  for (int i = 0; i < n; ++i) {
    const float* x_last = inputs + (static_cast<size_t>(i) * t + t - 1) * kAtremStepFeatures;
    const float* y = y_.data() + 3 * static_cast<size_t>(i);
    const float u0 = y[0] + x_last[2] * skip, u1 = y[1] + x_last[3] * skip;
    const float s = std::min(std::max(y[2], min_log_var), max_log_var);
    out.displacement_m[2 * i] = static_cast<float>(u0 * kAtremDisplacementScaleM);
    out.displacement_m[2 * i + 1] = static_cast<float>(u1 * kAtremDisplacementScaleM);
    const double sigma = kAtremDisplacementScaleM * std::exp(0.5 * s);
    out.sigma_m[i] = static_cast<float>(sigma);
    out.confidence[i] = static_cast<float>(std::exp(-sigma / shape_.confidence_sigma_ref_m));
  }
}

}  // namespace dtd3::perception
