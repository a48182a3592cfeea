#include "learner/learner_checkpoint.h"

#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/config/policy_input.h"
#include "common/perception/atrem_model.h"
#include "common/util/logging.h"
#include "learner/agent.h"
#include "learner/atrem_online.h"
#include "learner/checkpoint.h"
#include "learner/checkpoint_copies.h"

namespace dtd3::learner {
namespace {

namespace fs = std::filesystem;

// Beside the ATREM model in a checkpoint: its online training step count.
constexpr const char* kAtremStepsFile = "online_steps.txt";

// A contradiction of the configuration (exit 2): see ResumeLearner.
util::Status CheckPolicyInputOfCheckpoint(const config::Config& config, const std::string& resolved) {
  const util::StatusOr<std::optional<config::Config>> record = config::ReadPolicyInput(resolved);
  if (!record.ok()) return record.status();
  if (!record->has_value()) return util::Status::Ok();  // an older checkpoint
  const std::vector<config::InputDifference> diffs = config::DiffPolicyInput(**record, config);
  if (diffs.empty()) return util::Status::Ok();
  const config::InputDifference& d = diffs.front();
  throw config::ConfigError(d.field + " (" + d.given + ") does not match the checkpoint in " +
                            LearnerCheckpointDir(config) + ", trained with " + d.field + " " + d.saved + " (" +
                            std::to_string(diffs.size()) +
                            " setting(s) of its policy input differ); resume with the run's own configuration");
}

util::Status WriteAtremSteps(const std::string& dir, int64_t steps) {
  const std::string file = dir + "/" + kAtremStepsFile;
  DTD3_RETURN_IF_ERROR(WriteTextFile(file + ".tmp", std::to_string(steps) + "\n"));
  std::error_code ec;
  fs::rename(file + ".tmp", file, ec);
  if (ec) return util::Status::Internal("cannot rename " + file + ".tmp: " + ec.message());
  return util::Status::Ok();
}

}  // namespace

std::string LearnerCheckpointDir(const config::Config& config) {
  return (fs::path(config.run().run_dir()) / "checkpoint").string();
}

util::StatusOr<bool> ResumeLearner(const config::Config& config, Agent* agent) {
  const std::string dir = LearnerCheckpointDir(config);
  const util::StatusOr<std::string> resolved = ResolveCheckpointDir(dir);
  if (!resolved.ok()) return false;  // no checkpoint: a fresh run
  DTD3_RETURN_IF_ERROR(CheckPolicyInputOfCheckpoint(config, *resolved));
  DTD3_RETURN_IF_ERROR(agent->Load(dir));
  return true;
}

util::StatusOr<std::unique_ptr<AtremOnline>> StartOnlineAtrem(const config::Config& config) {
  const std::string checkpoint = LearnerCheckpointDir(config);
  std::string init = config.perception().atrem_init();
  std::string from = init.empty() ? "its seed's initial weights" : "perception.atrem_init " + init;
  int64_t steps = 0;
  if (const util::StatusOr<std::string> resolved = ResolveCheckpointDir(checkpoint); resolved.ok()) {
    const std::string dir = *resolved + "/atrem";
    if (fs::exists(dir + "/atrem_manifest.txt")) {
      init = dir;
      from = "checkpoint " + dir;
      std::ifstream in(dir + "/" + kAtremStepsFile);
      if (!(in >> steps) || steps < 0) {
        spdlog::warn("learner: {}/{} is missing or unreadable; ATREM's step count restarts at 0", dir, kAtremStepsFile);
        steps = 0;
      }
    } else {
      spdlog::warn("learner: checkpoint {} has no ATREM model; ATREM starts from {}", checkpoint, from);
    }
  }  // else no checkpoint: a fresh run
  auto atrem = std::make_unique<AtremOnline>(config);
  if (!init.empty()) {
    if (util::Status st = atrem->LoadModel(init); !st.ok()) {
      return util::Status(st.code(), "ATREM from " + from + ": " + st.message());
    }
  }
  atrem->ResumeSteps(steps);
  spdlog::info(
      "learner: training ATREM online from {} ({} parameters): one step of {} samples after every {} policy "
      "updates once {} samples are buffered",
      from, atrem->network().num_parameters(), config.perception().predictor().batch_size(),
      config.perception().online().train_every_updates(), config.perception().online().min_samples());
  return atrem;
}

util::Status SaveLearnerCheckpoint(const config::Config& config, const Agent& agent, const AtremOnline* atrem) {
  const std::string dir = LearnerCheckpointDir(config);
  DTD3_RETURN_IF_ERROR(agent.Save(dir));
  // What the policy's input means (a crash before this line leaves a
  // checkpoint without it, read as one from an older build).
  if (const util::Status st = config::WritePolicyInput(dir, config); !st.ok()) {
    return util::Status(st.code(), "policy-input record not written: " + st.message());
  }
  // The bundle's ATREM part beside the agent (a crash between the two
  // leaves a checkpoint without it: StartOnlineAtrem then says so), and its
  // step count, so a resumed learner's bundles go on counting.
  if (atrem != nullptr) {
    if (const util::Status st =
            perception::SaveAtremModel(dir + "/atrem", atrem->network(),
                                       "online training: " + std::to_string(atrem->steps()) +
                                           " steps, learner update " + std::to_string(agent.updates()));
        !st.ok()) {
      return util::Status(st.code(), "ATREM model not saved: " + st.message());
    }
    DTD3_RETURN_IF_ERROR(WriteAtremSteps(dir + "/atrem", atrem->steps()));
  }
  try {
    const std::string copy = dir + "-" + std::to_string(agent.updates());
    fs::remove_all(copy);
    fs::copy(dir, copy, fs::copy_options::recursive);
    PruneCheckpointCopies(dir, config.learner().checkpoints_kept());
  } catch (const fs::filesystem_error& e) {
    return util::Status::Internal(std::string("checkpoint copy: ") + e.what());
  }
  return util::Status::Ok();
}

}  // namespace dtd3::learner
