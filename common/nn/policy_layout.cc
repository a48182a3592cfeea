// policy_layout.h and policy.h's free functions; no LibTorch here (this
// file is compiled into dtd3_nn_core, which both dtd3_nn and dtd3_nn_lean
// link).
#include "common/nn/policy_layout.h"

#include <stdexcept>
#include <string>

#include "common/env/types.h"
#include "common/util/check.h"
#include "common/util/fnv1a.h"

namespace dtd3::nn {
namespace {

unsigned __int128 LinearCount(unsigned __int128 in, unsigned __int128 out) { return in * out + out; }

// A Linear(in, out)'s "<name>.weight" [out, in] and "<name>.bias" [out].
void AppendLinear(const char* name, int in, int out, std::vector<util::ParameterShape>* params) {
  params->push_back({std::string(name) + ".weight", {out, in}});
  params->push_back({std::string(name) + ".bias", {out}});
}

}  // namespace

// ------------------------------------------------------------- policy.h

const char* PolicyHeadName(PolicyHead head) { return head == PolicyHead::kGaussian ? "gaussian" : "deterministic"; }

std::optional<PolicyHead> ParsePolicyHead(std::string_view name) {
  if (name == "deterministic") return PolicyHead::kDeterministic;
  if (name == "gaussian") return PolicyHead::kGaussian;
  return std::nullopt;
}

const char* NetworkKindName(NetworkKind network) { return network == NetworkKind::kSetEncoder ? "set_encoder" : "mlp"; }

std::optional<NetworkKind> ParseNetworkKind(std::string_view name) {
  if (name == "mlp") return NetworkKind::kMlp;
  if (name == "set_encoder") return NetworkKind::kSetEncoder;
  return std::nullopt;
}

bool SetEncoderTakesStateDim(int state_dim) {
  return state_dim == env::kObsDimEgocentric || state_dim == env::kObsDimEgocentric + kSetEncoderFusedExtraDim;
}

uint64_t PolicyParameterCount(int obs_dim, int act_dim, int hidden, PolicyHead head, NetworkKind network) {
  if (obs_dim < 1 || act_dim < 1 || hidden < 1) return 0;
  if (head != PolicyHead::kDeterministic && head != PolicyHead::kGaussian) return 0;
  // mlp.h's (network.h's) layout, in 128 bits (int inputs: no overflow here).
  const unsigned __int128 in = static_cast<unsigned>(obs_dim), h = static_cast<unsigned>(hidden);
  const unsigned __int128 out = static_cast<unsigned>(act_dim) * (head == PolicyHead::kGaussian ? 2u : 1u);
  unsigned __int128 n = 0;
  if (network == NetworkKind::kMlp) {
    n = 2 * in /* obs mean, 1/std */ + LinearCount(in, h) + LinearCount(h, h) + LinearCount(h, out);
  } else if (network == NetworkKind::kSetEncoder) {
    if (out > (1u << 30)) return 0;
    const unsigned __int128 body = SetEncoderParameterCount(obs_dim, 0, hidden, static_cast<int>(out));
    if (body == 0) return 0;
    n = 2 * in + body;
  } else {
    return 0;
  }
  return n > (static_cast<unsigned __int128>(1) << 62) ? 0 : static_cast<uint64_t>(n);
}

// ------------------------------------------------------ policy_layout.h

int PolicyHeadOutputs(int act_dim, PolicyHead head) {
  DTD3_CHECK(act_dim >= 1) << "PolicyNetwork act_dim (" + std::to_string(act_dim) + ") must be >= 1";
  DTD3_CHECK(head == PolicyHead::kDeterministic || head == PolicyHead::kGaussian)
      << "PolicyNetwork head (" + std::to_string(static_cast<int>(head)) + ") is unknown";
  return head == PolicyHead::kGaussian ? 2 * act_dim : act_dim;
}

void CheckMlpDimensions(int in_dim, int hidden, int out_dim) {
  DTD3_CHECK(in_dim >= 1 && hidden >= 1 && out_dim >= 1) << "Mlp dimensions (in " + std::to_string(in_dim) +
                                                                ", hidden " + std::to_string(hidden) + ", out " +
                                                                std::to_string(out_dim) + ") must be >= 1";
}

std::vector<util::ParameterShape> MlpParameterShapes(int in_dim, int hidden, int out_dim) {
  CheckMlpDimensions(in_dim, hidden, out_dim);
  std::vector<util::ParameterShape> params;
  AppendLinear("fc1", in_dim, hidden, &params);
  AppendLinear("fc2", hidden, hidden, &params);
  AppendLinear("fc3", hidden, out_dim, &params);
  return params;
}

unsigned __int128 SetEncoderParameterCount(int state_dim, int act_in, int hidden, int out_dim) {
  if (!SetEncoderTakesStateDim(state_dim) || act_in < 0 || hidden < 1 || out_dim < 1) return 0;
  const bool fused = state_dim != env::kObsDimEgocentric;
  const unsigned __int128 w = kSetEncoderWidth, h = static_cast<unsigned>(hidden);
  const unsigned __int128 threat_in = kSetEncoderThreatFeatures + (fused ? kSetEncoderFusedFeatures : 0);
  return LinearCount(kSetEncoderStaticFeatures, w) + LinearCount(w, w) + LinearCount(threat_in, w) + LinearCount(w, w) +
         LinearCount(kSetEncoderHeadInputs + static_cast<unsigned>(act_in), h) + LinearCount(h, h) +
         LinearCount(h, static_cast<unsigned>(out_dim));
}

void CheckSetEncoderDimensions(int state_dim, int act_in, int hidden, int out_dim) {
  DTD3_CHECK(SetEncoderTakesStateDim(state_dim))
      << "set encoder: state_dim (" + std::to_string(state_dim) + ") must be " +
             std::to_string(env::kObsDimEgocentric) + " (env.observation EGOCENTRIC) or " +
             std::to_string(env::kObsDimEgocentric + kSetEncoderFusedExtraDim) +
             " (EGOCENTRIC with the 15 fused perception values)";
  DTD3_CHECK(act_in >= 0 && hidden >= 1 && out_dim >= 1) << "set encoder dimensions (act_in " + std::to_string(act_in) +
                                                                ", hidden " + std::to_string(hidden) + ", out " +
                                                                std::to_string(out_dim) + ") must be >= 0, >= 1, >= 1";
}

std::vector<util::ParameterShape> SetEncoderParameterShapes(int state_dim, int act_in, int hidden, int out_dim) {
  CheckSetEncoderDimensions(state_dim, act_in, hidden, out_dim);
  const bool fused = state_dim != env::kObsDimEgocentric;
  const int w = kSetEncoderWidth;
  std::vector<util::ParameterShape> params;
  AppendLinear("static_fc1", kSetEncoderStaticFeatures, w, &params);
  AppendLinear("static_fc2", w, w, &params);
  AppendLinear("threat_fc1", kSetEncoderThreatFeatures + (fused ? kSetEncoderFusedFeatures : 0), w, &params);
  AppendLinear("threat_fc2", w, w, &params);
  AppendLinear("head_fc1", kSetEncoderHeadInputs + act_in, hidden, &params);
  AppendLinear("head_fc2", hidden, hidden, &params);
  AppendLinear("head_fc3", hidden, out_dim, &params);
  return params;
}

std::vector<util::ParameterShape> PolicyParameterShapes(int obs_dim, int act_dim, int hidden, PolicyHead head,
                                                        NetworkKind network) {
  const int out = PolicyHeadOutputs(act_dim, head);
  if (network == NetworkKind::kSetEncoder) return SetEncoderParameterShapes(obs_dim, /*act_in=*/0, hidden, out);
  DTD3_CHECK(network == NetworkKind::kMlp)
      << "network kind (" + std::to_string(static_cast<int>(network)) + ") is unknown";
  return MlpParameterShapes(obs_dim, hidden, out);
}

uint64_t PolicyLayoutHashOf(NetworkKind network, PolicyHead head, int obs_dim, int act_dim, int hidden,
                            const std::vector<util::ParameterShape>& params) {
  std::string layout = std::string("policy:obsnorm;") +
                       (network == NetworkKind::kSetEncoder ? "network=set_encoder;" : "") +
                       (head == PolicyHead::kGaussian ? "head=gaussian;" : "") + "obs=" + std::to_string(obs_dim) +
                       ";act=" + std::to_string(act_dim) + ";hidden=" + std::to_string(hidden) + ";";
  util::AppendParameterShapes(params, &layout);
  return util::Fnv1a(layout);
}

uint64_t PolicyLayoutHashFor(int obs_dim, int act_dim, int hidden, PolicyHead head, NetworkKind network) {
  return PolicyLayoutHashOf(network, head, obs_dim, act_dim, hidden,
                            PolicyParameterShapes(obs_dim, act_dim, hidden, head, network));
}

}  // namespace dtd3::nn
