// dtd3 export: a checkpoint's actor as a TorchScript module with its
// observation normaliser inside, plus a JSON manifest, for running the
// policy outside this project (torch.jit.load in Python, torch::jit::load
// in C++; examples/run_exported_policy.cc drives an episode with it).
//
// DIR/actor.pt: forward(state: float32 [B, state_dim]) -> actions [B, 2]
//   in [-1, 1], the deterministic action of either head (tanh of the
//   Gaussian's mean for SAC), the same function as the checkpoint's
//   PolicyNetwork::Forward (a test holds them within 1e-5). state is the
//   simulator's raw observation when the manifest's "front_end" is "none";
//   else the perception front end's state, which the module does not
//   compute (the manifest names its inputs).
// DIR/manifest.json: format, agent kind, network, head, the observation
//   layout and every state slot's name, action bounds and meaning, the
//   layout hash, updates, the training commit (if the checkpoint recorded
//   it) and the exporter's, and the run's evaluation reports if the
//   checkpoint sits in a run directory that has them (<run>/eval/*.json).
//
// In the LibTorch target dtd3_policy_export (the header is torch-free).
#ifndef DTD3_LEARNER_POLICY_EXPORT_H_
#define DTD3_LEARNER_POLICY_EXPORT_H_

#include <string>

#include "common/util/status.h"
#include "idl/config.pb.h"
#include "learner/checkpoint_policy.h"

namespace dtd3::learner {

inline constexpr char kExportFormat[] = "dtd3-policy-export-1";

// `config` is the checkpoint's (AdoptPolicyInput applied): it names the
// state. Creates `out_dir`; INTERNAL when a file cannot be written.
[[nodiscard]] util::Status ExportPolicy(const CheckpointPolicy& checkpoint, const config::Config& config,
                                        const std::string& out_dir);

// Whether an export's manifest (the text of manifest.json) fits an
// environment of `config`: the same format, observation layout, state size
// and front end. FAILED_PRECONDITION naming both sides otherwise.
[[nodiscard]] util::Status CheckExportFits(const std::string& manifest_json, const config::Config& config);

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_POLICY_EXPORT_H_
