// PolicyNetwork: the actor as the actor processes run it, with a torch-free
// interface. Two implementations, linked one or the other: policy.cc
// (LibTorch, library dtd3_nn, both networks) and policy_lean.cc (no
// LibTorch, dtd3_nn_lean, for a lean actor: the MLP only, run by
// mlp_forward.h; constructing a set encoder throws std::invalid_argument).
// Both take parameter counts, names and layout hashes from policy_layout.h,
// so they load the same flat vectors; policy_layout_test.cc checks that
// they compute the same actions.
//
//   clip((obs - mean) / std) - Linear(obs, h) - ReLU - Linear(h, h) - ReLU
//   - Linear(h, out) - head
//
// That is the MLP network (NetworkKind::kMlp, the default). The set encoder
// (kSetEncoder, docs/AGENTS.md "Networks", common/nn/network.h) replaces the
// MLP with a permutation-invariant encoder of the state's obstacle and
// threat slots ahead of the same three-layer head; it takes the EGOCENTRIC
// state (72 values, or 87 with the 15 fused perception values).
//
// Two heads (PolicyHead):
//   kDeterministic (TD3, DDPG, ...): out = act, action = tanh(y).
//   kGaussian (SAC): out = 2 act, y = [mean, log_std]; log_std is clamped to
//     [kGaussianLogStdMin, kGaussianLogStdMax]; the policy is the
//     tanh-squashed Gaussian a = tanh(mean + exp(log_std) eps), eps ~ N(0, I).
//     Forward is its deterministic (evaluation) action tanh(mean); Sample
//     draws from it with normals the caller supplies (reproducible with the
//     caller's own generator).
//
// The input normalisation (nn::ObsNormalizer, common/nn/obs_normalizer.h) is
// part of the network: its statistics are the first 2 x obs_dim floats of the
// flat vector, so they travel with the weights and the checkpoint.
//
// Actors call Forward once per tick for all their environment copies, and
// LoadFlatParameters whenever the learner broadcasts new weights. The flat
// vector holds every parameter as float32 in a fixed order (obs_mean [obs],
// obs_inv_std [obs], fc1.weight [h, obs], fc1.bias, fc2.weight [h, h], fc2.bias, fc3.weight [out, h],
// fc3.bias; row-major); learner agents produce exactly this layout
// (Agent::ActorParameters), and LayoutHash (which includes the head) lets a
// receiver reject weights of a different shape or head before loading them.
//
// Threading: Forward and Sample may run concurrently with other Forward and
// Sample calls;
// LoadFlatParameters must not run concurrently with anything on the same
// object (callers swap under their own lock). The constructor does not touch
// global thread settings; call SetTorchThreads once at process start.
#ifndef DTD3_COMMON_NN_POLICY_H_
#define DTD3_COMMON_NN_POLICY_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

namespace dtd3::nn {

enum class PolicyHead {
  kDeterministic = 0,  // act_dim outputs, tanh
  kGaussian = 1,       // 2 act_dim outputs (mean, then log_std), tanh-squashed Gaussian
};

// The Gaussian head's log_std bounds (shared with the SAC learner, which
// clamps identically, so actor and learner sample the same distribution).
inline constexpr float kGaussianLogStdMin = -5.0f;
inline constexpr float kGaussianLogStdMax = 2.0f;

// "deterministic" / "gaussian" (the checkpoint manifest's policy_head).
const char* PolicyHeadName(PolicyHead head);
// Inverse of PolicyHeadName; nullopt for any other name.
std::optional<PolicyHead> ParsePolicyHead(std::string_view name);

// The network between the normalised state and the head (agent.network).
enum class NetworkKind {
  kMlp = 0,         // Linear-ReLU-Linear-ReLU-Linear over the whole state
  kSetEncoder = 1,  // per-entity encoders, masked pooling, then that head MLP
};
// "mlp" / "set_encoder" (the checkpoint manifest's network).
const char* NetworkKindName(NetworkKind network);
// Inverse of NetworkKindName; nullopt for any other name.
std::optional<NetworkKind> ParseNetworkKind(std::string_view name);
// The state sizes the set encoder takes: the EGOCENTRIC observation (72)
// and that plus the 15 fused perception values (87).
bool SetEncoderTakesStateDim(int state_dim);

// PolicyNetwork(obs_dim, act_dim, hidden, seed, head, network).num_parameters()
// computed without building it (no allocation): what a checkpoint loader
// compares with the files before it trusts a manifest's dimensions. 0 when
// a dimension is < 1, the head or network is unknown, the set encoder does
// not take obs_dim, or the count exceeds 2^62.
uint64_t PolicyParameterCount(int obs_dim, int act_dim, int hidden, PolicyHead head = PolicyHead::kDeterministic,
                              NetworkKind network = NetworkKind::kMlp);

class PolicyNetwork {
 public:
  // A dimension < 1 or a set encoder that does not take obs_dim is a
  // DTD3_CHECK (the checkpoint loader checks them first). Initial weights are
  // PyTorch's default Linear init drawn from a private generator seeded with
  // `seed`, with the identity normalisation (mean 0, 1/std 1); they are
  // normally overwritten by LoadFlatParameters.
  PolicyNetwork(int obs_dim, int act_dim, int hidden, uint64_t seed = 0, PolicyHead head = PolicyHead::kDeterministic,
                NetworkKind network = NetworkKind::kMlp);
  ~PolicyNetwork();
  PolicyNetwork(PolicyNetwork&&) noexcept;
  PolicyNetwork& operator=(PolicyNetwork&&) noexcept;
  PolicyNetwork(const PolicyNetwork&) = delete;
  PolicyNetwork& operator=(const PolicyNetwork&) = delete;

  // obs: [batch, obs_dim] row-major; actions_out: [batch, act_dim], each in
  // [-1, 1]. Writes straight into actions_out (no copy of the output; the
  // LibTorch build runs under c10::InferenceMode). batch == 0 is a no-op; batch < 0
  // is a DTD3_CHECK. Cost: one MLP pass, O(batch * h * (obs+h+act)).
  // Deterministic for both heads (the Gaussian head's tanh(mean)).
  void Forward(const float* obs, int batch, float* actions_out) const;

  // Gaussian head only: actions_out = tanh(mean + exp(log_std) * eps) with
  // eps = standard_normals [batch, act_dim] (row-major, the caller's draws),
  // so zero normals give exactly Forward's actions. Same cost and batch rules
  // as Forward; the deterministic head is a DTD3_CHECK.
  void Sample(const float* obs, int batch, const float* standard_normals, float* actions_out) const;

  // All parameters in the fixed order above (the set encoder's: the
  // statistics, then its modules in network.h's order); size num_parameters().
  std::vector<float> FlatParameters() const;
  // n must be num_parameters() (a DTD3_CHECK; actors check a bundle's sizes
  // first, actor/weights_bundle.h).
  void LoadFlatParameters(const float* flat, size_t n);
  void LoadFlatParameters(const std::vector<float>& flat) { LoadFlatParameters(flat.data(), flat.size()); }

  size_t num_parameters() const;
  // Hash of (network, head, obs_dim, act_dim, hidden, parameter names and
  // shapes); the MLP's is the one every build before the set encoder computed.
  // Equal hashes mean a flat vector from one network loads into the other
  // and means the same policy. The deterministic head's hash is the one
  // every build before the Gaussian head computed.
  uint64_t LayoutHash() const;

  int obs_dim() const;
  int act_dim() const;  // the action's size (not the Gaussian head's 2 act_dim outputs)
  int hidden() const;
  PolicyHead head() const;
  NetworkKind network() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Sets LibTorch's intra-op thread count to n (n >= 1, a DTD3_CHECK) and, on the first call only, the inter-op count to
// n as well (LibTorch allows that once, before any inter-op work). If the
// process's BLAS is OpenBLAS, its pool is also set to n (the lean build has
// no LibTorch and sets only that). Call it from main()
// before any network runs. OPENBLAS_NUM_THREADS should still be set in the
// environment before the process starts (OpenBLAS sizes its pool when it is
// loaded, and a pthread OpenBLAS pool oversubscribes the cores otherwise).
void SetTorchThreads(int n);

}  // namespace dtd3::nn

#endif  // DTD3_COMMON_NN_POLICY_H_
