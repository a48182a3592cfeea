#include "learner/checkpoint_policy.h"

#include <filesystem>

#include "common/config/config.h"
#include "common/config/policy_input.h"
#include "common/perception/front_end.h"
#include "common/perception/pipeline_policy.h"
#include "common/policy/network_policy.h"
#include "common/policy/state_dim.h"
#include "learner/checkpoint.h"

namespace dtd3::learner {
namespace {

// The built policy: owns the network's handle, the network policy and the
// front end (if any) in front of it, and forwards every call to the outer one.
class OwnedPolicy : public policy::BatchPolicy {
 public:
  OwnedPolicy(std::shared_ptr<nn::PolicyNetwork> network, const std::string& name) : network_(std::move(network)) {
    network_policy_ = std::make_unique<policy::NetworkPolicy>(network_.get(), name);
  }
  void SetFrontEnd(std::unique_ptr<perception::ObservationPipeline> front_end) {
    pipeline_policy_ = std::make_unique<perception::PipelinePolicy>(std::move(front_end), network_policy_.get());
  }

  std::string name() const override { return outer().name(); }
  int obs_dim() const override { return outer().obs_dim(); }
  int act_dim() const override { return outer().act_dim(); }
  void Act(const float* obs, int n, float* actions) override { outer().Act(obs, n, actions); }
  void ActCopies(const float* obs, const int* copies, int n, float* actions) override {
    outer().ActCopies(obs, copies, n, actions);
  }
  bool samples_exploration() const override { return outer().samples_exploration(); }
  void Sample(const float* obs, int n, const float* standard_normals, float* actions) override {
    outer().Sample(obs, n, standard_normals, actions);
  }
  void BeginEpisode(int copy) override { outer().BeginEpisode(copy); }
  void ObserveExecutedActions(const float* actions, int n) override { outer().ObserveExecutedActions(actions, n); }
  void ObserveSensorFrames(const env::SensorFrame* const* frames, int n) override {
    outer().ObserveSensorFrames(frames, n);
  }
  int TrackEstimates(int copy, env::TrackEstimate* out, int capacity) const override {
    return outer().TrackEstimates(copy, out, capacity);
  }

 private:
  policy::BatchPolicy& outer() const {
    return pipeline_policy_ ? static_cast<policy::BatchPolicy&>(*pipeline_policy_) : *network_policy_;
  }

  std::shared_ptr<nn::PolicyNetwork> network_;
  std::unique_ptr<policy::NetworkPolicy> network_policy_;
  std::unique_ptr<perception::PipelinePolicy> pipeline_policy_;
};

const char* OnOff(bool b) { return b ? "true" : "false"; }

}  // namespace

util::StatusOr<CheckpointPolicy> CheckpointPolicy::Load(const std::string& dir) {
  CheckpointPolicy loaded;
  loaded.dir_ = dir;
  auto in_checkpoint = [&dir](const util::Status& s) {
    return util::Status(s.code(), "checkpoint " + dir + ": " + s.message());
  };
  util::StatusOr<std::unique_ptr<nn::PolicyNetwork>> network = LoadPolicyFromCheckpoint(dir);
  if (!network.ok()) return in_checkpoint(network.status());
  loaded.network_ = std::move(network).value();
  util::StatusOr<std::string> resolved = ResolveCheckpointDir(dir);
  if (!resolved.ok()) return in_checkpoint(resolved.status());
  loaded.resolved_ = *resolved;
  util::StatusOr<CheckpointManifest> manifest = ReadManifest(loaded.resolved_);
  if (!manifest.ok()) return in_checkpoint(manifest.status());
  loaded.kind_ = manifest->kind;
  loaded.updates_ = manifest->updates;
  util::StatusOr<std::optional<config::Config>> record = config::ReadPolicyInput(loaded.resolved_);
  if (!record.ok()) return in_checkpoint(record.status());
  loaded.policy_input_ = *record;
  return loaded;
}

util::StatusOr<std::vector<std::string>> CheckpointPolicy::AdoptPolicyInput(const std::vector<std::string>& overrides,
                                                                            config::Config* config) const {
  std::vector<std::string> notes;
  if (!policy_input_.has_value()) {
    notes.push_back("warning: checkpoint " + dir_ +
                    " does not record its policy-input settings (written by an older build); evaluating it with "
                    "this configuration's env.observation " +
                    config::EnvConfig::ObservationLayout_Name(config->env().observation()) + ", perception.pag_kf " +
                    OnOff(config->perception().pag_kf()) + ", perception.atrem " + OnOff(config->perception().atrem()) +
                    ". If it was trained otherwise, pass the training run's configuration: --config <run "
                    "dir>/config.textproto");
    return notes;
  }
  config::Config adopted = *config;
  try {
    for (const config::InputDifference& d : config::ResolvePolicyInput(*policy_input_, overrides, &adopted)) {
      notes.push_back(d.field + " " + d.saved + ", as the checkpoint was trained (the configuration says " + d.given +
                      ")");
    }
    config::Validate(adopted);
  } catch (const std::exception& e) {
    return util::Status::InvalidArgument("checkpoint " + dir_ + ": " + e.what());
  }
  *config = std::move(adopted);
  return notes;
}

util::StatusOr<std::unique_ptr<policy::BatchPolicy>> CheckpointPolicy::MakePolicy(const config::Config& config,
                                                                                  int num_copies) const {
  const policy::PolicyStateLayout layout = policy::PolicyStateLayoutFor(config);
  if (network_->obs_dim() != layout.size()) {
    return util::Status::InvalidArgument(
        "checkpoint " + dir_ + ": its policy takes " + std::to_string(network_->obs_dim()) +
        " inputs, but the policy state of this configuration has " + std::to_string(layout.size()) +
        " (env.observation " + config::EnvConfig::ObservationLayout_Name(config.env().observation()) +
        ", perception.pag_kf " + OnOff(config.perception().pag_kf()) + ", perception.atrem " +
        OnOff(config.perception().atrem()) + "); evaluate with the configuration the run was trained with");
  }
  // Named after the agent that trained it (TD3, ITD3, ...), for the results table.
  auto built = std::make_unique<OwnedPolicy>(network_, kind_);
  if (!layout.raw()) {
    // The same front end the actors ran: the policy sees filtered states.
    // With ATREM: the model of the checkpoint's bundle (saved beside the
    // policy by a learner that trained it online), else atrem_init.
    std::string atrem_dir;
    if (config.perception().atrem()) {
      const std::string saved = resolved_ + "/atrem";
      if (std::filesystem::exists(saved + "/atrem_manifest.txt")) {
        atrem_dir = saved;
      } else if (config.perception().atrem_init().empty()) {
        return util::Status::InvalidArgument("checkpoint " + dir_ + " has no ATREM model (" + saved +
                                             ") and perception.atrem_init is empty: its policy would run with an "
                                             "untrained ATREM");
      }
    }
    try {
      built->SetFrontEnd(perception::BuildPerceptionFrontEnd(config, num_copies, atrem_dir).pipeline);
    } catch (const std::runtime_error& e) {  // the model does not fit the configuration
      return util::Status::InvalidArgument("checkpoint " + dir_ + ": " + e.what());
    }
  }
  return std::unique_ptr<policy::BatchPolicy>(std::move(built));
}

}  // namespace dtd3::learner
