#include "learner/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "common/util/build_info.h"
#include "common/util/check.h"
#include "common/util/parse_int.h"

namespace dtd3::learner {
namespace {

namespace fs = std::filesystem;

constexpr char kFormat[] = "dtd3-checkpoint-v1";
constexpr char kManifest[] = "manifest.txt";
constexpr char kPolicyFile[] = "policy.f32";

using util::Status;
using util::StatusOr;

Status Fsync(const fs::path& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) return Status::Internal("checkpoint: cannot open " + path.string() + " for fsync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) return Status::Internal("checkpoint: fsync " + path.string() + ": " + std::strerror(err));
  return Status::Ok();
}

std::string ParentOrDot(const fs::path& p) { return p.has_parent_path() ? p.parent_path().string() : std::string("."); }

// The whole of a (small) file, or the failure naming it.
StatusOr<std::string> ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound("checkpoint: cannot read " + path);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Status::DataLoss("checkpoint: read error in " + path);
  return text.str();
}

}  // namespace

StatusOr<std::string> BeginCheckpoint(const std::string& dir) {
  const fs::path tmp = dir + ".tmp";
  std::error_code ec;
  fs::remove_all(tmp, ec);
  if (ec) return Status::Internal("checkpoint: cannot remove stale " + tmp.string() + ": " + ec.message());
  fs::create_directories(tmp, ec);
  if (ec) return Status::Internal("checkpoint: cannot create " + tmp.string() + ": " + ec.message());
  return tmp.string();
}

Status CommitCheckpoint(const std::string& dir) {
  const fs::path target = dir, tmp = dir + ".tmp", old = dir + ".old";
  std::error_code ec;
  for (fs::directory_iterator it(tmp, ec), end; !ec && it != end; it.increment(ec)) {
    DTD3_RETURN_IF_ERROR(Fsync(it->path(), false));
  }
  if (ec) return Status::Internal("checkpoint: cannot list " + tmp.string() + ": " + ec.message());
  DTD3_RETURN_IF_ERROR(Fsync(tmp, true));
  if (fs::exists(target, ec)) {
    fs::remove_all(old, ec);
    fs::rename(target, old, ec);
    if (ec) return Status::Internal("checkpoint: cannot move " + target.string() + " aside: " + ec.message());
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    return Status::Internal("checkpoint: cannot rename " + tmp.string() + " to " + target.string() + ": " +
                            ec.message());
  }
  DTD3_RETURN_IF_ERROR(Fsync(ParentOrDot(fs::absolute(target)), true));
  fs::remove_all(old, ec);  // best effort: a leftover .old is harmless
  return Status::Ok();
}

StatusOr<std::string> ResolveCheckpointDir(const std::string& dir) {
  std::error_code ec;
  if (fs::exists(fs::path(dir) / kManifest, ec)) return dir;
  if (fs::exists(fs::path(dir + ".old") / kManifest, ec)) return dir + ".old";
  return Status::NotFound("checkpoint: no checkpoint at " + dir + " (no " + kManifest + ")");
}

Status WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return Status::Internal("checkpoint: cannot write " + path);
  return Status::Ok();
}

Status WriteManifest(const std::string& checkpoint_dir, const CheckpointManifest& m) {
  std::ostringstream text;
  text << "format " << kFormat << "\n"
       << "kind " << m.kind << "\n"
       << "obs_dim " << m.obs_dim << "\n"
       << "act_dim " << m.act_dim << "\n"
       << "hidden " << m.hidden << "\n"
       << "policy_head " << nn::PolicyHeadName(m.policy_head) << "\n"
       << "network " << nn::NetworkKindName(m.network) << "\n"
       << "policy_layout_hash " << m.policy_layout_hash << "\n"
       << "policy_floats " << m.policy_floats << "\n"
       << "updates " << m.updates << "\n"
       << "commit " << util::BuildCommit() << "\n";
  return WriteTextFile((fs::path(checkpoint_dir) / kManifest).string(), text.str());
}

StatusOr<CheckpointManifest> ReadManifest(const std::string& checkpoint_dir) {
  const std::string path = (fs::path(checkpoint_dir) / kManifest).string();
  StatusOr<std::string> text = ReadWholeFile(path);
  if (!text.ok()) return text.status();
  std::map<std::string, std::string> values;
  std::istringstream in(*text);
  std::string key, value;
  while (in >> key >> value) values[key] = value;
  auto bad = [&path](const std::string& what) { return Status::DataLoss("checkpoint: " + path + ": " + what); };
  for (const char* k : {"format", "kind", "obs_dim", "act_dim", "hidden", "policy_layout_hash", "policy_floats",
                        "updates"}) {
    if (values.find(k) == values.end()) return bad(std::string("missing key '") + k + "'");
  }
  if (values["format"] != kFormat) return bad("format (" + values["format"] + ") is not " + kFormat);
  CheckpointManifest m;
  m.kind = values["kind"];
  if (auto it = values.find("commit"); it != values.end()) m.commit = it->second;  // absent before the key
  auto integer = [&](const char* k, auto* out) -> Status {
    if (!util::ParseWholeInt(values[k], out))
      return bad(std::string("malformed value of ") + k + " (" + values[k] + ")");
    return Status::Ok();
  };
  DTD3_RETURN_IF_ERROR(integer("obs_dim", &m.obs_dim));
  DTD3_RETURN_IF_ERROR(integer("act_dim", &m.act_dim));
  DTD3_RETURN_IF_ERROR(integer("hidden", &m.hidden));
  DTD3_RETURN_IF_ERROR(integer("policy_layout_hash", &m.policy_layout_hash));
  DTD3_RETURN_IF_ERROR(integer("policy_floats", &m.policy_floats));
  DTD3_RETURN_IF_ERROR(integer("updates", &m.updates));
  if (auto it = values.find("policy_head"); it != values.end()) {  // absent before the Gaussian head: deterministic
    const std::optional<nn::PolicyHead> head = nn::ParsePolicyHead(it->second);
    if (!head) return bad("policy_head (" + it->second + ") is not deterministic or gaussian");
    m.policy_head = *head;
  }
  if (auto it = values.find("network"); it != values.end()) {  // absent before the set encoder: mlp
    const std::optional<nn::NetworkKind> network = nn::ParseNetworkKind(it->second);
    if (!network) return bad("network (" + it->second + ") is not mlp or set_encoder");
    m.network = *network;
  }
  return m;
}

Status WritePolicyFile(const std::string& checkpoint_dir, const std::vector<float>& flat) {
  const std::string path = (fs::path(checkpoint_dir) / kPolicyFile).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(flat.data()), static_cast<std::streamsize>(flat.size() * sizeof(float)));
  out.close();
  if (!out) return Status::Internal("checkpoint: cannot write " + path);
  return Status::Ok();
}

Status FinishCheckpoint(const std::string& tmp, const std::string& dir, const std::vector<float>& policy,
                        const std::string& agent_config_text, CheckpointManifest manifest) {
  DTD3_RETURN_IF_ERROR(WritePolicyFile(tmp, policy));
  DTD3_RETURN_IF_ERROR(WriteTextFile(tmp + "/agent_config.textproto", agent_config_text));
  manifest.policy_floats = policy.size();
  DTD3_RETURN_IF_ERROR(WriteManifest(tmp, manifest));  // last: a manifest means the files are complete
  return CommitCheckpoint(dir);
}

Status CheckManifestMatches(const std::string& dir, const CheckpointManifest& saved,
                            const CheckpointManifest& expected) {
  auto mismatch = [&dir](const std::string& field, const std::string& s, const std::string& e) {
    return Status::FailedPrecondition("checkpoint " + dir + ": " + field + " (" + s + ") does not match the agent (" +
                                      e + ")");
  };
  if (saved.kind != expected.kind) return mismatch("kind", saved.kind, expected.kind);
  if (saved.obs_dim != expected.obs_dim) {
    return mismatch("obs_dim", std::to_string(saved.obs_dim), std::to_string(expected.obs_dim));
  }
  if (saved.act_dim != expected.act_dim) {
    return mismatch("act_dim", std::to_string(saved.act_dim), std::to_string(expected.act_dim));
  }
  if (saved.hidden != expected.hidden) {
    return mismatch("hidden", std::to_string(saved.hidden), std::to_string(expected.hidden));
  }
  if (saved.policy_head != expected.policy_head) {
    return mismatch("policy_head", nn::PolicyHeadName(saved.policy_head), nn::PolicyHeadName(expected.policy_head));
  }
  if (saved.network != expected.network) {
    return mismatch("network", nn::NetworkKindName(saved.network), nn::NetworkKindName(expected.network));
  }
  return Status::Ok();
}

StatusOr<std::string> ResolveMatchingCheckpoint(const std::string& dir, const CheckpointManifest& expected) {
  StatusOr<std::string> resolved = ResolveCheckpointDir(dir);
  if (!resolved.ok()) return resolved.status();
  StatusOr<CheckpointManifest> saved = ReadManifest(*resolved);
  if (!saved.ok()) return saved.status();
  DTD3_RETURN_IF_ERROR(CheckManifestMatches(*resolved, *saved, expected));
  return resolved;
}

StatusOr<std::unique_ptr<nn::PolicyNetwork>> LoadPolicyFromCheckpoint(const std::string& dir) {
  StatusOr<std::string> found = ResolveCheckpointDir(dir);
  if (!found.ok()) return found.status();
  const std::string& resolved = *found;
  StatusOr<CheckpointManifest> manifest = ReadManifest(resolved);
  if (!manifest.ok()) return manifest.status();
  const CheckpointManifest& m = *manifest;
  const std::string path = (fs::path(resolved) / kPolicyFile).string();
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return Status::NotFound("checkpoint: cannot read " + path);
  const auto bytes = static_cast<uint64_t>(in.tellg());
  // The manifest's dimensions are trusted only once they agree with
  // policy.f32, so a corrupt manifest cannot make us build (allocate) a
  // network larger than the file (found by fuzz_checkpoint, docs/FUZZING.md).
  const uint64_t floats = nn::PolicyParameterCount(m.obs_dim, m.act_dim, m.hidden, m.policy_head, m.network);
  if (floats == 0) {
    return Status::DataLoss("checkpoint: " + resolved + ": bad dimensions in manifest (obs_dim " +
                            std::to_string(m.obs_dim) + ", act_dim " + std::to_string(m.act_dim) + ", hidden " +
                            std::to_string(m.hidden) + ", network " + nn::NetworkKindName(m.network) + ")");
  }
  if (bytes != floats * sizeof(float) || m.policy_floats != floats) {
    return Status::DataLoss("checkpoint: " + path + " holds " + std::to_string(bytes) + " bytes, expected " +
                            std::to_string(floats * sizeof(float)));
  }
  auto policy = std::make_unique<nn::PolicyNetwork>(m.obs_dim, m.act_dim, m.hidden, /*seed=*/0, m.policy_head,
                                                    m.network);
  if (policy->LayoutHash() != m.policy_layout_hash) {
    return Status::FailedPrecondition("checkpoint: " + resolved + ": policy_layout_hash (" +
                                      std::to_string(m.policy_layout_hash) +
                                      ") does not match this build's PolicyNetwork (" +
                                      std::to_string(policy->LayoutHash()) + ")");
  }
  DTD3_CHECK(policy->num_parameters() == floats) << "PolicyParameterCount disagrees with PolicyNetwork";
  std::vector<float> flat(policy->num_parameters());
  in.seekg(0);
  in.read(reinterpret_cast<char*>(flat.data()), static_cast<std::streamsize>(bytes));
  if (!in) return Status::DataLoss("checkpoint: short read of " + path);
  policy->LoadFlatParameters(flat);
  return policy;
}

}  // namespace dtd3::learner
