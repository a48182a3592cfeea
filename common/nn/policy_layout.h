// The torch-free half of the policy networks (torch-free library
// dtd3_nn_core): the parameter names and shapes of the MLP and the set
// encoder (network.h's modules, in their parameter order), parameter
// counts, layout hashes and the argument checks both PolicyNetwork
// implementations share. The LibTorch build (policy.cc, network.cc, the
// learner's agents) and the torch-free one (policy_lean.cc) both compute
// their counts and hashes here, so a flat vector one produces loads into the
// other; policy_layout_test.cc checks these lists against the torch
// modules' named_parameters().
//
// policy.h's free functions (PolicyHeadName, ParsePolicyHead,
// NetworkKindName, ParseNetworkKind, SetEncoderTakesStateDim,
// PolicyParameterCount) are implemented in policy_layout.cc as well.
#ifndef DTD3_COMMON_NN_POLICY_LAYOUT_H_
#define DTD3_COMMON_NN_POLICY_LAYOUT_H_

#include <cstdint>
#include <vector>

#include "common/nn/policy.h"
#include "common/util/parameter_layout.h"

namespace dtd3::nn {

// The set encoder's sizes (network.h describes the architecture).
inline constexpr int kSetEncoderWidth = 64;      // per-entity embedding
inline constexpr int kSetEncoderGlobalDim = 15;  // g in network.h
inline constexpr int kSetEncoderStaticFeatures = 6;
inline constexpr int kSetEncoderThreatFeatures = 9;  // without the fused values
inline constexpr int kSetEncoderFusedFeatures = 3;   // future position (2), confidence
inline constexpr int kSetEncoderFusedExtraDim = 15;  // = policy::kFusedExtraDim
inline constexpr int kSetEncoderHeadInputs = kSetEncoderGlobalDim + 4 * kSetEncoderWidth;  // 271, + act_in

// The network's outputs for a head: act_dim (deterministic) or 2 act_dim
// (Gaussian: mean, then log_std). act_dim < 1 or an unknown head is a
// DTD3_CHECK naming the value.
int PolicyHeadOutputs(int act_dim, PolicyHead head);

// DTD3_CHECK that every MLP dimension is >= 1, naming them.
void CheckMlpDimensions(int in_dim, int hidden, int out_dim);
// DTD3_CHECK that a set encoder takes these: SetEncoderTakesStateDim(state_dim),
// act_in >= 0, hidden >= 1, out_dim >= 1.
void CheckSetEncoderDimensions(int state_dim, int act_in, int hidden, int out_dim);

// Mlp(in_dim, hidden, out_dim)'s parameters (mlp.h): fc1.weight [h, in],
// fc1.bias [h], fc2.weight [h, h], fc2.bias, fc3.weight [out, h],
// fc3.bias [out]. Bad dimensions are a DTD3_CHECK (CheckMlpDimensions).
std::vector<util::ParameterShape> MlpParameterShapes(int in_dim, int hidden, int out_dim);

// SetEncoderImpl(state_dim, act_in, hidden, out_dim)'s parameters
// (network.h's order). Bad dimensions are a DTD3_CHECK
// (CheckSetEncoderDimensions).
std::vector<util::ParameterShape> SetEncoderParameterShapes(int state_dim, int act_in, int hidden, int out_dim);

// SetEncoderImpl(state_dim, act_in, hidden, out_dim)'s parameter count, 0
// if it does not take those (128-bit arithmetic, no allocation).
unsigned __int128 SetEncoderParameterCount(int state_dim, int act_in, int hidden, int out_dim);

// PolicyNetwork(obs_dim, act_dim, hidden, *, head, network)'s network
// parameters: the flat vector after its 2 obs_dim statistics (obs_mean,
// obs_inv_std). Bad arguments are a DTD3_CHECK.
std::vector<util::ParameterShape> PolicyParameterShapes(int obs_dim, int act_dim, int hidden, PolicyHead head,
                                                        NetworkKind network);

// FNV-1a 64 over "policy:obsnorm;" + ("network=set_encoder;" for the set
// encoder) + ("head=gaussian;" for the Gaussian head) +
// "obs=<obs_dim>;act=<act_dim>;hidden=<h>;" + "<name>:<d0>x<d1>;" for every
// entry of `params` (the network's parameters). act_dim is the action's
// size, not the Gaussian head's 2 act_dim outputs, so a deterministic
// policy with 2 act outputs never matches a Gaussian one. These are the
// strings every build before this file hashed.
uint64_t PolicyLayoutHashOf(NetworkKind network, PolicyHead head, int obs_dim, int act_dim, int hidden,
                            const std::vector<util::ParameterShape>& params);

// PolicyNetwork(obs_dim, act_dim, hidden, *, head, network).LayoutHash()
// without building it. Bad arguments are a DTD3_CHECK.
uint64_t PolicyLayoutHashFor(int obs_dim, int act_dim, int hidden, PolicyHead head = PolicyHead::kDeterministic,
                             NetworkKind network = NetworkKind::kMlp);

}  // namespace dtd3::nn

#endif  // DTD3_COMMON_NN_POLICY_LAYOUT_H_
