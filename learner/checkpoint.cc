#include "learner/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "common/util/check.h"

namespace dtd3::learner {
namespace {

namespace fs = std::filesystem;

constexpr char kFormat[] = "dtd3-checkpoint-v1";
constexpr char kManifest[] = "manifest.txt";
constexpr char kPolicyFile[] = "policy.f32";

[[noreturn]] void Fail(const std::string& what) { throw std::runtime_error("checkpoint: " + what); }

void Fsync(const fs::path& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) Fail("cannot open " + path.string() + " for fsync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) Fail("fsync " + path.string() + ": " + std::strerror(errno));
}

std::string ParentOrDot(const fs::path& p) { return p.has_parent_path() ? p.parent_path().string() : std::string("."); }

}  // namespace

std::string BeginCheckpoint(const std::string& dir) {
  const fs::path tmp = dir + ".tmp";
  std::error_code ec;
  fs::remove_all(tmp, ec);
  if (ec) Fail("cannot remove stale " + tmp.string() + ": " + ec.message());
  fs::create_directories(tmp, ec);
  if (ec) Fail("cannot create " + tmp.string() + ": " + ec.message());
  return tmp.string();
}

void CommitCheckpoint(const std::string& dir) {
  const fs::path target = dir, tmp = dir + ".tmp", old = dir + ".old";
  for (const auto& entry : fs::directory_iterator(tmp)) Fsync(entry.path(), false);
  Fsync(tmp, true);
  std::error_code ec;
  if (fs::exists(target)) {
    fs::remove_all(old, ec);
    fs::rename(target, old, ec);
    if (ec) Fail("cannot move " + target.string() + " aside: " + ec.message());
  }
  fs::rename(tmp, target, ec);
  if (ec) Fail("cannot rename " + tmp.string() + " to " + target.string() + ": " + ec.message());
  Fsync(ParentOrDot(fs::absolute(target)), true);
  fs::remove_all(old, ec);  // best effort: a leftover .old is harmless
}

std::string ResolveCheckpointDir(const std::string& dir) {
  if (fs::exists(fs::path(dir) / kManifest)) return dir;
  if (fs::exists(fs::path(dir + ".old") / kManifest)) return dir + ".old";
  Fail("no checkpoint at " + dir + " (no " + kManifest + ")");
}

void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) Fail("cannot write " + path);
}

void WriteManifest(const std::string& checkpoint_dir, const CheckpointManifest& m) {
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
       << "updates " << m.updates << "\n";
  WriteTextFile((fs::path(checkpoint_dir) / kManifest).string(), text.str());
}

CheckpointManifest ReadManifest(const std::string& checkpoint_dir) {
  const std::string path = (fs::path(checkpoint_dir) / kManifest).string();
  std::ifstream in(path);
  if (!in) Fail("cannot read " + path);
  std::map<std::string, std::string> values;
  std::string key, value;
  while (in >> key >> value) values[key] = value;
  auto get = [&](const std::string& k) -> const std::string& {
    auto it = values.find(k);
    if (it == values.end()) Fail(path + ": missing key '" + k + "'");
    return it->second;
  };
  if (get("format") != kFormat) {
    Fail(path + ": format (" + get("format") + ") is not " + kFormat);
  }
  CheckpointManifest m;
  try {
    m.kind = get("kind");
    m.obs_dim = std::stoi(get("obs_dim"));
    m.act_dim = std::stoi(get("act_dim"));
    m.hidden = std::stoi(get("hidden"));
    const auto head = values.find("policy_head");  // absent before the Gaussian head: deterministic
    if (head != values.end()) m.policy_head = nn::ParsePolicyHead(head->second.c_str());
    const auto network = values.find("network");  // absent before the set encoder: mlp
    if (network != values.end()) m.network = nn::ParseNetworkKind(network->second.c_str());
    m.policy_layout_hash = std::stoull(get("policy_layout_hash"));
    m.policy_floats = std::stoull(get("policy_floats"));
    m.updates = std::stoll(get("updates"));
  } catch (const std::logic_error& e) {  // stoi & co., Parse*: invalid_argument / out_of_range
    Fail(path + ": malformed value (" + e.what() + ")");
  }
  return m;
}

void WritePolicyFile(const std::string& checkpoint_dir, const std::vector<float>& flat) {
  const std::string path = (fs::path(checkpoint_dir) / kPolicyFile).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(flat.data()), static_cast<std::streamsize>(flat.size() * sizeof(float)));
  out.close();
  if (!out) Fail("cannot write " + path);
}

void FinishCheckpoint(const std::string& tmp, const std::string& dir, const std::vector<float>& policy,
                      const std::string& agent_config_text, CheckpointManifest manifest) {
  WritePolicyFile(tmp, policy);
  WriteTextFile(tmp + "/agent_config.textproto", agent_config_text);
  manifest.policy_floats = policy.size();
  WriteManifest(tmp, manifest);  // last: a manifest means the files are complete
  CommitCheckpoint(dir);
}

void CheckManifestMatches(const std::string& dir, const CheckpointManifest& saved,
                          const CheckpointManifest& expected) {
  auto mismatch = [&dir](const std::string& field, const std::string& s, const std::string& e) {
    throw std::runtime_error("checkpoint " + dir + ": " + field + " (" + s + ") does not match the agent (" + e + ")");
  };
  if (saved.kind != expected.kind) mismatch("kind", saved.kind, expected.kind);
  if (saved.obs_dim != expected.obs_dim) {
    mismatch("obs_dim", std::to_string(saved.obs_dim), std::to_string(expected.obs_dim));
  }
  if (saved.act_dim != expected.act_dim) {
    mismatch("act_dim", std::to_string(saved.act_dim), std::to_string(expected.act_dim));
  }
  if (saved.hidden != expected.hidden) mismatch("hidden", std::to_string(saved.hidden), std::to_string(expected.hidden));
  if (saved.policy_head != expected.policy_head) {
    mismatch("policy_head", nn::PolicyHeadName(saved.policy_head), nn::PolicyHeadName(expected.policy_head));
  }
  if (saved.network != expected.network) {
    mismatch("network", nn::NetworkKindName(saved.network), nn::NetworkKindName(expected.network));
  }
}

std::unique_ptr<nn::PolicyNetwork> LoadPolicyFromCheckpoint(const std::string& dir) {
  const std::string resolved = ResolveCheckpointDir(dir);
  const CheckpointManifest m = ReadManifest(resolved);
  const std::string path = (fs::path(resolved) / kPolicyFile).string();
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) Fail("cannot read " + path);
  const auto bytes = static_cast<uint64_t>(in.tellg());
  // The manifest's dimensions are trusted only once they agree with
  // policy.f32, so a corrupt manifest cannot make us build (allocate) a
  // network larger than the file (found by fuzz_checkpoint, docs/FUZZING.md).
  const uint64_t floats = nn::PolicyParameterCount(m.obs_dim, m.act_dim, m.hidden, m.policy_head, m.network);
  if (floats == 0) {
    Fail(resolved + ": bad dimensions in manifest (obs_dim " + std::to_string(m.obs_dim) + ", act_dim " +
         std::to_string(m.act_dim) + ", hidden " + std::to_string(m.hidden) + ", network " +
         nn::NetworkKindName(m.network) + ")");
  }
  if (bytes != floats * sizeof(float) || m.policy_floats != floats) {
    Fail(path + " holds " + std::to_string(bytes) + " bytes, expected " + std::to_string(floats * sizeof(float)));
  }
  std::unique_ptr<nn::PolicyNetwork> policy;
  try {
    policy = std::make_unique<nn::PolicyNetwork>(m.obs_dim, m.act_dim, m.hidden, /*seed=*/0, m.policy_head, m.network);
  } catch (const std::invalid_argument& e) {
    Fail(resolved + ": bad dimensions in manifest (" + e.what() + ")");
  }
  if (policy->LayoutHash() != m.policy_layout_hash) {
    Fail(resolved + ": policy_layout_hash (" + std::to_string(m.policy_layout_hash) +
         ") does not match this build's PolicyNetwork (" + std::to_string(policy->LayoutHash()) + ")");
  }
  DTD3_CHECK(policy->num_parameters() == floats) << "PolicyParameterCount disagrees with PolicyNetwork";
  std::vector<float> flat(policy->num_parameters());
  in.seekg(0);
  in.read(reinterpret_cast<char*>(flat.data()), static_cast<std::streamsize>(bytes));
  if (!in) Fail("short read of " + path);
  policy->LoadFlatParameters(flat);
  return policy;
}

}  // namespace dtd3::learner
