// fuzz_checkpoint: a checkpoint directory (learner/checkpoint.h) through
// the evaluation loader `dtd3 eval --checkpoint` runs:
// LoadPolicyFromCheckpoint = ReadManifest + a PolicyNetwork of the
// manifest's dimensions + policy.f32. The input is manifest.txt, a NUL
// byte, then policy.f32 (without a NUL the whole input is the manifest
// and policy.f32 is empty).
// Contracts: a bad checkpoint fails with a Status naming the file (no
// exception, no crash, no allocation beyond what the files
// hold); an accepted one gives a network whose weights are the file's.
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "learner/checkpoint.h"
#include "tests/fuzz/fuzz_common.h"

using namespace dtd3;

namespace {

// One scratch directory per process, removed when the process exits.
struct Scratch {
  Scratch()
      : dir((std::filesystem::temp_directory_path() / ("dtd3_fuzz_checkpoint_" + std::to_string(getpid()))).string()) {
    std::filesystem::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  const std::string dir;
};

const std::string& ScratchDir() {
  static const Scratch scratch;
  return scratch.dir;
}

void WriteFile(const std::string& path, const uint8_t* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& dir = ScratchDir();
  const uint8_t* nul = static_cast<const uint8_t*>(std::memchr(data, 0, size));
  const size_t manifest_size = nul ? static_cast<size_t>(nul - data) : size;
  WriteFile(dir + "/manifest.txt", data, manifest_size);
  const size_t policy_at = nul ? manifest_size + 1 : size;
  WriteFile(dir + "/policy.f32", data + policy_at, size - policy_at);
  util::StatusOr<std::unique_ptr<nn::PolicyNetwork>> loaded = learner::LoadPolicyFromCheckpoint(dir);
  if (!loaded.ok()) {
    DTD3_FUZZ_ASSERT(!loaded.status().message().empty());
    return 0;
  }
  const std::unique_ptr<nn::PolicyNetwork>& policy = *loaded;
  const std::vector<float> flat = policy->FlatParameters();
  DTD3_FUZZ_ASSERT(flat.size() * sizeof(float) == size - policy_at);
  DTD3_FUZZ_ASSERT(std::memcmp(flat.data(), data + policy_at, size - policy_at) == 0);
  return 0;
}
