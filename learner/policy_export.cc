#include "learner/policy_export.h"

#include <torch/script.h>
#include <torch/torch.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/env/observation_names.h"
#include "common/env/types.h"
#include "common/nn/network.h"
#include "common/nn/obs_normalizer.h"
#include "common/nn/policy_layout.h"
#include "common/policy/state_dim.h"
#include "common/util/json_fields.h"
#include "learner/checkpoint.h"

namespace dtd3::learner {
namespace {

namespace fs = std::filesystem;

std::string AttributeName(const std::string& parameter) {  // "fc1.weight" -> "fc1_weight"
  std::string s = parameter;
  for (char& c : s) {
    if (c == '.') c = '_';
  }
  return s;
}

// TorchScript of forward(state) for the network of `kind`, reading the
// attributes ExportPolicy registers; the same operations, in the same
// order, as nn::PolicyNetwork's LibTorch forward (common/nn/policy.cc,
// network.cc).
std::string ForwardSource(nn::NetworkKind kind, int act_dim, int threat_features) {
  std::ostringstream s;
  s << "def forward(self, state: Tensor) -> Tensor:\n"
    << "    x = torch.clamp((state - self.obs_mean) * self.obs_inv_std, " << -nn::kObsNormClip << ", "
    << nn::kObsNormClip << ")\n";
  if (kind == nn::NetworkKind::kMlp) {
    s << "    h = torch.relu(torch.addmm(self.fc1_bias, x, self.fc1_weight.t()))\n"
      << "    h = torch.relu(torch.addmm(self.fc2_bias, h, self.fc2_weight.t()))\n"
      << "    y = torch.addmm(self.fc3_bias, h, self.fc3_weight.t())\n";
  } else {
    s << "    b = state.size(0)\n"
      << "    s = state.index_select(1, self.static_index).view([b, " << env::kStaticSlots << ", "
      << nn::kSetEncoderStaticFeatures << "])\n"
      << "    sm = s.narrow(2, 2, 1).gt(0).float()\n"
      << "    s = s * sm\n"
      << "    t = state.index_select(1, self.threat_index).view([b, " << env::kDynamicSlots << ", " << threat_features
      << "])\n"
      << "    prox = t.narrow(2, 2, 1)\n"
      << "    tm = prox.gt(0).float()\n"
      << "    dist = torch.clamp_min(torch.log(torch.clamp_min(prox, 1e-12)) * " << -env::kEgoProximityScaleM << " + "
      << nn::kSetEncoderRadiiM << ", 0.0)\n"
      << "    p = t.narrow(2, 0, 2) * dist\n"
      << "    v = t.narrow(2, 3, 2) * " << nn::kSetEncoderVMaxMps << "\n"
      << "    tca = torch.clamp(torch.neg((p * v).sum(2, True)) / ((v * v).sum(2, True) + 1e-6), 0.0, "
      << nn::kSetEncoderHorizonS << ")\n"
      << "    miss = torch.sqrt(torch.square(p + v * tca).sum(2, True))\n"
      << "    tf = torch.cat([t, tca / " << nn::kSetEncoderHorizonS << ", torch.clamp_max(miss / "
      << nn::kSetEncoderMissScaleM << ", " << nn::kSetEncoderMissMax << ")], 2) * tm\n"
      << "    hs = torch.relu(torch.addmm(self.static_fc1_bias, s.reshape([b * " << env::kStaticSlots << ", "
      << nn::kSetEncoderStaticFeatures << "]), self.static_fc1_weight.t()))\n"
      << "    hs = torch.relu(torch.addmm(self.static_fc2_bias, hs, self.static_fc2_weight.t())).view([b, "
      << env::kStaticSlots << ", -1])\n"
      << "    ht = torch.relu(torch.addmm(self.threat_fc1_bias, tf.reshape([b * " << env::kDynamicSlots
      << ", tf.size(2)]), self.threat_fc1_weight.t()))\n"
      << "    ht = torch.relu(torch.addmm(self.threat_fc2_bias, ht, self.threat_fc2_weight.t())).view([b, "
      << env::kDynamicSlots << ", -1])\n"
      << "    hsm = hs * sm\n"
      << "    htm = ht * tm\n"
      << "    ps = torch.cat([hsm.amax(1), hsm.sum(1) / torch.clamp_min(sm.sum(1), 1.0)], 1)\n"
      << "    pt = torch.cat([htm.amax(1), htm.sum(1) / torch.clamp_min(tm.sum(1), 1.0)], 1)\n"
      << "    g = x.index_select(1, self.global_index)\n"
      << "    h = torch.relu(torch.addmm(self.head_fc1_bias, torch.cat([g, ps, pt], 1), self.head_fc1_weight.t()))\n"
      << "    h = torch.relu(torch.addmm(self.head_fc2_bias, h, self.head_fc2_weight.t()))\n"
      << "    y = torch.addmm(self.head_fc3_bias, h, self.head_fc3_weight.t())\n";
  }
  s << "    return torch.tanh(y.narrow(1, 0, " << act_dim << "))\n";
  return s.str();
}

std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The string after the first "key": in a flat JSON text, or "" if absent.
std::string JsonString(const std::string& json, const std::string& key) {
  const std::string needle = "\"" + key + "\":";
  size_t at = json.find(needle);
  if (at == std::string::npos) return "";
  at = json.find('"', at + needle.size());
  if (at == std::string::npos) return "";
  const size_t end = json.find('"', at + 1);
  return end == std::string::npos ? "" : json.substr(at + 1, end - at - 1);
}

std::string FrontEndName(const config::Config& config) {
  if (config.perception().atrem()) return "pag_kf+atrem";
  return config.perception().pag_kf() ? "pag_kf" : "none";
}

}  // namespace

util::Status ExportPolicy(const CheckpointPolicy& checkpoint, const config::Config& config,
                          const std::string& out_dir) {
  const nn::PolicyNetwork& policy = checkpoint.network();
  const int d = policy.obs_dim(), act = policy.act_dim();
  const policy::PolicyStateLayout layout = policy::PolicyStateLayoutFor(config);
  if (layout.size() != d) {
    return util::Status::InvalidArgument("checkpoint " + checkpoint.dir() + ": its policy takes " + std::to_string(d) +
                                         " inputs, the configuration's state has " + std::to_string(layout.size()));
  }
  util::StatusOr<CheckpointManifest> manifest = ReadManifest(checkpoint.resolved_dir());
  if (!manifest.ok()) return manifest.status();
  try {
    torch::NoGradGuard no_grad;
    const std::vector<float> flat = policy.FlatParameters();
    nn::Network net(policy.network(), d, /*act_in=*/0, policy.hidden(), nn::PolicyHeadOutputs(act, policy.head()));
    nn::LoadFlatParameters(net, flat.data() + 2 * d, flat.size() - 2 * static_cast<size_t>(d));
    torch::jit::Module module("dtd3_actor");
    module.register_buffer("obs_mean", torch::from_blob(const_cast<float*>(flat.data()), {1, d}).clone());
    module.register_buffer("obs_inv_std", torch::from_blob(const_cast<float*>(flat.data()) + d, {1, d}).clone());
    for (const auto& p : net->named_parameters()) {
      module.register_parameter(AttributeName(p.key()), p.value().detach().clone(), /*is_buffer=*/false);
    }
    int threat_features = 0;
    if (nn::SetEncoderImpl* enc = net.encoder()) {
      module.register_buffer("global_index", enc->global_index().clone());
      module.register_buffer("static_index", enc->static_index().clone());
      module.register_buffer("threat_index", enc->threat_index().clone());
      threat_features = static_cast<int>(enc->threat_index().numel() / env::kDynamicSlots);
    }
    module.define(ForwardSource(policy.network(), act, threat_features));
    module.eval();
    fs::create_directories(out_dir);
    module.save((fs::path(out_dir) / "actor.pt").string());
  } catch (const std::exception& e) {  // c10::Error: a failed define or save
    return util::Status::Internal("export to " + out_dir + ": " + e.what());
  }

  const std::vector<std::string> names = env::PolicyStateNames(config.env(), layout.future);
  std::ostringstream j;
  j << "{\n  \"format\": " << Quoted(kExportFormat) << ",\n"
    << "  \"module\": \"actor.pt\",\n"
    << "  \"agent_kind\": " << Quoted(checkpoint.kind()) << ",\n"
    << "  \"network\": " << Quoted(nn::NetworkKindName(policy.network())) << ",\n"
    << "  \"policy_head\": " << Quoted(nn::PolicyHeadName(policy.head())) << ",\n"
    << "  \"hidden\": " << policy.hidden() << ",\n"
    << "  \"updates\": " << checkpoint.updates() << ",\n"
    << "  \"policy_layout_hash\": \"" << std::hex << manifest->policy_layout_hash << std::dec << "\",\n"
    << "  \"training_commit\": " << Quoted(manifest->commit.empty() ? "unknown" : manifest->commit) << ",\n"
    << "  \"observation_layout\": " << Quoted(config::EnvConfig::ObservationLayout_Name(config.env().observation()))
    << ",\n"
    << "  \"observation_dim\": " << layout.obs_dim << ",\n"
    << "  \"state_dim\": " << d << ",\n"
    << "  \"front_end\": " << Quoted(FrontEndName(config)) << ",\n"
    << "  \"input\": "
    << Quoted(layout.raw() ? "the simulator's observation, float32 [B, state_dim], slots as named"
                           : "the perception front end's state (the observation with filtered threat slots and 15 "
                             "fused values), float32 [B, state_dim]; the module does not run the front end")
    << ",\n  \"state_names\": [";
  for (size_t i = 0; i < names.size(); ++i) j << (i ? ", " : "") << Quoted(names[i]);
  j << "],\n"
    << "  \"action_dim\": " << act << ",\n"
    << "  \"action_low\": [-1, -1],\n  \"action_high\": [1, 1],\n"
    << "  \"action_names\": [\"forward_acceleration\", \"turn_rate\"],\n"
    << "  \"action_scale\": {\"forward_acceleration_mps2\": " << config.env().u_max_mps2()
    << ", \"turn_rate_radps\": " << config.env().w_max_radps() << "},\n"
    << "  \"evaluations\": {";
  // The run's reports, when the checkpoint is <run>/checkpoint and <run>/eval holds them.
  const fs::path eval_dir = fs::path(checkpoint.resolved_dir()).parent_path() / "eval";
  bool first = true;
  if (fs::is_directory(eval_dir)) {
    std::vector<fs::path> reports;
    for (const auto& entry : fs::directory_iterator(eval_dir)) {
      if (entry.path().extension() == ".json") reports.push_back(entry.path());
    }
    std::sort(reports.begin(), reports.end());
    for (const fs::path& r : reports) {
      j << (first ? "\n    " : ",\n    ") << Quoted(r.stem().string()) << ": " << ReadText(r);
      first = false;
    }
  }
  j << (first ? "}\n}\n" : "\n  }\n}\n");
  std::ofstream out(fs::path(out_dir) / "manifest.json", std::ios::trunc);
  out << j.str();
  if (!out.flush()) return util::Status::Internal("cannot write " + out_dir + "/manifest.json");
  return util::Status::Ok();
}

util::Status CheckExportFits(const std::string& manifest_json, const config::Config& config) {
  const std::string format = JsonString(manifest_json, "format");
  if (format != kExportFormat) {
    return util::Status::FailedPrecondition("manifest format '" + format + "' is not " + kExportFormat);
  }
  const std::string layout = JsonString(manifest_json, "observation_layout");
  const std::string given = config::EnvConfig::ObservationLayout_Name(config.env().observation());
  const int state_dim = static_cast<int>(util::JsonNumber(manifest_json, "state_dim", -1));
  const std::string front_end = JsonString(manifest_json, "front_end");
  if (layout != given || state_dim != policy::PolicyStateDim(config) || front_end != FrontEndName(config)) {
    return util::Status::FailedPrecondition(
        "the exported policy takes observation layout " + layout + " with front end " + front_end + " (" +
        std::to_string(state_dim) + " values), but this environment gives " + given + " with front end " +
        FrontEndName(config) + " (" + std::to_string(policy::PolicyStateDim(config)) + " values)");
  }
  return util::Status::Ok();
}

}  // namespace dtd3::learner
