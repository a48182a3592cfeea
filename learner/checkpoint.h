// Checkpoint directories: layout, atomic replacement, and the evaluation
// loader. Torch-free (the torch archive is written by each agent's .cc).
//
// A checkpoint is a directory:
//   manifest.txt           "key value" lines: format, kind, obs_dim, act_dim,
//                          hidden, policy_head, network, policy_layout_hash,
//                          policy_floats, updates, commit (policy_head,
//                          network and commit are optional: a manifest without policy_head,
//                          from a build before the Gaussian head, is
//                          deterministic; one without network, from a build
//                          before the set encoder, is mlp)
//   agent_config.textproto the AgentConfig the agent was built with
//   state.pt               agent-specific torch archive (networks, targets,
//                          optimizers, RNG state)
//   policy.f32             the actor as the flat float32 vector of
//                          nn::PolicyNetwork (host byte order)
//   policy_input.textproto what the policy's input means: env.observation
//                          and the perception settings (written by the
//                          learner service after the agent's Save;
//                          common/config/policy_input.h)
//   atrem/                 the online ATREM model, when it trained one
//
// Writers build everything in "<dir>.tmp" (BeginCheckpoint) and publish it
// with CommitCheckpoint, which renames the old checkpoint to "<dir>.old",
// the new one to "<dir>", then deletes "<dir>.old". A crash leaves either
// "<dir>" or "<dir>.old" complete; readers go through ResolveCheckpointDir,
// which falls back to "<dir>.old". Files are fsync'ed before the renames.
// Not safe against two writers of the same `dir` at once.
#ifndef DTD3_LEARNER_CHECKPOINT_H_
#define DTD3_LEARNER_CHECKPOINT_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/nn/policy.h"
#include "common/util/status.h"
#include "common/util/status_or.h"

namespace dtd3::learner {

struct CheckpointManifest {
  std::string kind;  // AgentConfig.Kind name, e.g. "TD3"
  // The git commit of the build that wrote it (util::BuildCommit); empty
  // for a checkpoint from before the key. WriteManifest writes the running
  // build's, whatever this holds.
  std::string commit;
  int obs_dim = 0;
  int act_dim = 0;
  int hidden = 0;
  // The actor's head: deterministic (TD3 family, DDPG) or gaussian (SAC).
  nn::PolicyHead policy_head = nn::PolicyHead::kDeterministic;
  // The actor's and critics' network (agent.network): mlp or set_encoder.
  nn::NetworkKind network = nn::NetworkKind::kMlp;
  uint64_t policy_layout_hash = 0;
  uint64_t policy_floats = 0;
  int64_t updates = 0;
};

// Every call returns its expected failures (a missing, unreadable or
// corrupt file; a full disk) as a Status naming the file and the cause
// (docs/ARCHITECTURE.md, "Errors"): NOT_FOUND when there is no checkpoint,
// DATA_LOSS when a file is corrupt or truncated, FAILED_PRECONDITION when
// it belongs to another agent, INTERNAL when a write or rename fails.

// Creates an empty "<dir>.tmp" (removing a stale one) and returns its path.
[[nodiscard]] util::StatusOr<std::string> BeginCheckpoint(const std::string& dir);
// Fsyncs every file in "<dir>.tmp" and atomically replaces `dir` with it.
[[nodiscard]] util::Status CommitCheckpoint(const std::string& dir);
// `dir` if it holds a manifest, else "<dir>.old" if that does (a crash
// between CommitCheckpoint's renames); NOT_FOUND otherwise.
[[nodiscard]] util::StatusOr<std::string> ResolveCheckpointDir(const std::string& dir);

[[nodiscard]] util::Status WriteManifest(const std::string& checkpoint_dir, const CheckpointManifest& manifest);
// DATA_LOSS naming the file and the missing or bad key.
[[nodiscard]] util::StatusOr<CheckpointManifest> ReadManifest(const std::string& checkpoint_dir);

[[nodiscard]] util::Status WriteTextFile(const std::string& path, const std::string& text);
[[nodiscard]] util::Status WritePolicyFile(const std::string& checkpoint_dir, const std::vector<float>& flat);

// What every agent's Save does after writing its state.pt into `tmp` (from
// BeginCheckpoint(dir)): policy.f32 from `policy`, agent_config.textproto
// from `agent_config_text`, the manifest last (with policy_floats set from
// `policy`), then CommitCheckpoint(dir).
[[nodiscard]] util::Status FinishCheckpoint(const std::string& tmp, const std::string& dir,
                                            const std::vector<float>& policy, const std::string& agent_config_text,
                                            CheckpointManifest manifest);

// FAILED_PRECONDITION ("checkpoint DIR: FIELD (saved) does not match the
// agent (expected)") unless `saved`'s kind, obs_dim, act_dim, hidden,
// policy_head and network are `expected`'s.
[[nodiscard]] util::Status CheckManifestMatches(const std::string& dir, const CheckpointManifest& saved,
                                                const CheckpointManifest& expected);

// Resolves `dir`, reads its manifest and checks it against `expected`:
// the directory to load the agent's files from. What every agent's Load
// does first.
[[nodiscard]] util::StatusOr<std::string> ResolveMatchingCheckpoint(const std::string& dir,
                                                                    const CheckpointManifest& expected);

// Evaluation loader: a PolicyNetwork with the checkpoint's dims, head,
// network and actor weights (from manifest.txt + policy.f32; no optimizer state, no
// torch archive). Its Forward is the deterministic policy for either head.
// Fails if the checkpoint is missing, its policy file has the wrong size,
// or its layout hash does not match.
[[nodiscard]] util::StatusOr<std::unique_ptr<nn::PolicyNetwork>> LoadPolicyFromCheckpoint(const std::string& dir);

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_CHECKPOINT_H_
