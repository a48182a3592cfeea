// Private to common/nn and learner/ (includes <torch/torch.h> through
// mlp.h): the networks behind agent.network, for the actor's PolicyNetwork
// and the learner's actors and critics. docs/AGENTS.md, "Networks", has the
// architecture and its reasons.
//
// Network is either kind behind one call, forward(input, raw):
//   input [B, state_dim + act_in]: the NORMALISED state, then (critics,
//         act_in > 0) the action: exactly what the MLP reads;
//   raw   [B, state_dim]: the same rows before normalisation (a RawState,
//         which keeps the set encoder's entity features for the next
//         network); the MLP ignores it (it may be undefined for the MLP).
// The MLP path is nn::Mlp unchanged (same modules, parameter names, order,
// initialisation draws and layout hash as before the set encoder).
//
// SetEncoder (state_dim 72: env.observation EGOCENTRIC; 87: plus the 15
// fused perception values of common/policy/state_dim.h):
//   global g [15]   = input columns UAV pos, vel, goal pos, dist, dir (0..8),
//                     heading cos, sin (29, 30), ego goal dir, ego vel (34..37)
//   static i [6]    = raw: ego bearing (2), proximity, world rel pos (2), radius
//   threat j [9|12] = raw: ego bearing (2), proximity, ego rel velocity (2),
//                     world rel pos (2), [future pos (2), confidence (1)],
//                     t_ca / T, min(miss / 10 m, 5) (below)
//   present iff proximity > 0 (an absent entity's features are zeroed)
//   e = ReLU(L2(ReLU(L1(x))))  per kind, 64 wide, shared by the slots
//   pool = [masked max, masked mean] over present entities (0 if none)
//   out = L5(ReLU(L4(ReLU(L3([g, pool_static, pool_threat, act])))))
// The planner features: with d = -10 m ln(proximity) + kSetEncoderRadiiM the
// centre distance, p = bearing d (m) and v = ego rel velocity x
// kSetEncoderVMaxMps (m/s), t_ca = clamp(-p.v / (|v|^2 + 1e-6), 0, T) with
// T = kSetEncoderHorizonS, and miss = |p + v t_ca|.
// Parameters, in order: static_fc1 [64, 6], static_fc2 [64, 64],
// threat_fc1 [64, 9|12], threat_fc2 [64, 64], head_fc1 [h, 271 + act_in],
// head_fc2 [h, h], head_fc3 [out, h] (weight then bias for each).
#ifndef DTD3_COMMON_NN_NETWORK_H_
#define DTD3_COMMON_NN_NETWORK_H_

#include <torch/torch.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "common/nn/mlp.h"
#include "common/nn/policy.h"
#include "common/nn/policy_layout.h"

namespace dtd3::nn {

// The sizes (kSetEncoderWidth, ...), the parameter shapes and counts are in
// the torch-free policy_layout.h.

// The planner features' geometry: env.uav_radius_m + env.threat.radius_m and
// env.v_max_mps at their defaults (0.5 + 1.5 m, 3 m/s). Other settings only
// rescale the features consistently for the learner and the actors.
inline constexpr double kSetEncoderRadiiM = 2.0;
inline constexpr double kSetEncoderVMaxMps = 3.0;
inline constexpr double kSetEncoderHorizonS = 10.0;
inline constexpr double kSetEncoderMissScaleM = 10.0;
inline constexpr double kSetEncoderMissMax = 5.0;  // miss / scale is clamped to this (50 m)

// The raw rows [B, state_dim] a network reads beside its normalised input,
// with the set encoder's entity features of those rows: the first encoder
// that reads a RawState computes them and every later one reuses them. They
// hold no parameters and need no gradient, so the 5-8 encoders one update
// runs over s and s' share them (docs/AGENTS.md, "Networks"). Copies share
// the cache; a RawState converted from a tensor for one call caches for that
// call only. The rows must not change while a RawState holds them.
class RawState {
 public:
  RawState() = default;
  // Implicit: call sites pass tensors.
  RawState(torch::Tensor rows) : rows_(std::move(rows)) {}  // NOLINT(google-explicit-constructor)

  const torch::Tensor& rows() const { return rows_; }

 private:
  friend class SetEncoderImpl;
  struct Entities {
    torch::Tensor statics, static_mask, threats, threat_mask;
  };
  torch::Tensor rows_;
  mutable std::shared_ptr<const Entities> entities_;  // null until an encoder reads the rows
};

class SetEncoderImpl : public torch::nn::Module {
 public:
  // Needs SetEncoderTakesStateDim(state_dim), act_in >= 0, hidden >= 1 and
  // out_dim >= 1 (DTD3_CHECKs: the configuration was validated).
  SetEncoderImpl(int state_dim, int act_in, int hidden, int out_dim);

  // Throws c10::Error unless raw's rows are [input rows, state_dim].
  torch::Tensor forward(const torch::Tensor& input, const RawState& raw);

  // The entity features of raw rows [B, state_dim] (absent entities zeroed)
  // and their masks [B, slots, 1] (1 = present). No autograd needed.
  void StaticFeatures(const torch::Tensor& raw, torch::Tensor* features, torch::Tensor* mask) const;
  void ThreatFeatures(const torch::Tensor& raw, torch::Tensor* features, torch::Tensor* mask) const;

  int state_dim() const { return state_dim_; }
  int act_in() const { return act_in_; }
  int in_dim() const { return state_dim_ + act_in_; }
  int hidden() const { return hidden_; }
  int out_dim() const { return out_dim_; }
  bool fused() const { return fused_; }
  // The int64 column indices of the global features (into the normalised
  // input) and of the static and threat slots' features (into the raw
  // rows), in the order the encoder reads them (for dtd3 export).
  const torch::Tensor& global_index() const { return global_index_; }
  const torch::Tensor& static_index() const { return static_index_; }
  const torch::Tensor& threat_index() const { return threat_index_; }

 private:
  // raw's entity features, computed on its first read.
  const RawState::Entities& EntitiesOf(const RawState& raw) const;

  int state_dim_, act_in_, hidden_, out_dim_;
  bool fused_;
  torch::Tensor global_index_, static_index_, threat_index_;  // int64 column indices (not parameters)
  torch::nn::Linear static_fc1_{nullptr}, static_fc2_{nullptr}, threat_fc1_{nullptr}, threat_fc2_{nullptr};
  torch::nn::Linear head_fc1_{nullptr}, head_fc2_{nullptr}, head_fc3_{nullptr};
};
TORCH_MODULE(SetEncoder);

// A network of either kind; a shared handle like a torch ModuleHolder
// (copies refer to the same module). `*net` and `net->` reach the module
// (parameters(), save, load, eval).
class Network {
 public:
  Network() = default;
  Network(std::nullptr_t) {}  // NOLINT: empty, like Mlp(nullptr)
  // MLP: Mlp(state_dim + act_in, hidden, out_dim). Bad dimensions are a
  // DTD3_CHECK.
  Network(NetworkKind kind, int state_dim, int act_in, int hidden, int out_dim);

  bool is_empty() const { return module_ == nullptr; }
  NetworkKind kind() const { return kind_; }
  torch::nn::Module* operator->() const { return module_.get(); }
  torch::nn::Module& operator*() const { return *module_; }
  MlpImpl* mlp() const { return mlp_; }              // null for the set encoder
  SetEncoderImpl* encoder() const { return encoder_; }  // null for the MLP

  torch::Tensor forward(const torch::Tensor& input, const RawState& raw) const;

  int state_dim() const { return state_dim_; }
  int in_dim() const;
  int hidden() const;
  int out_dim() const;

 private:
  NetworkKind kind_ = NetworkKind::kMlp;
  std::shared_ptr<torch::nn::Module> module_;
  MlpImpl* mlp_ = nullptr;
  SetEncoderImpl* encoder_ = nullptr;
  int state_dim_ = 0;
};

// mlp.h's functions for either kind (the MLP's are those functions).
// ResetParameters draws every Linear of the set encoder, in parameter order,
// from PyTorch's default distribution.
void ResetParameters(Network& net, at::Generator& generator);
void CopyParameters(const Network& src, const Network& dst);
size_t CountParameters(const Network& net);
void FlattenParameters(const Network& net, float* out);
void LoadFlatParameters(Network& net, const float* flat, size_t n);
size_t PolicyParameterCount(const Network& actor);
void FlattenPolicy(const std::vector<float>& obs_mean, const std::vector<float>& obs_inv_std, const Network& actor,
                   std::vector<float>* out);
// The MLP's is mlp.h's. The set encoder's hashes
// "policy:obsnorm;network=set_encoder;" + ("head=gaussian;") +
// "obs=<state_dim>;act=<act>;hidden=<h>;" and the parameters' names and
// shapes, so neither kind's weights load into the other.
uint64_t PolicyLayoutHash(const Network& actor, PolicyHead head = PolicyHead::kDeterministic);

}  // namespace dtd3::nn

#endif  // DTD3_COMMON_NN_NETWORK_H_
