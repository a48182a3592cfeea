// Test helper for the Python module's tests: a learner checkpoint without
// a cluster (learner/test_checkpoint.h).
//   dtd3_make_test_checkpoint OUT_DIR [path=value ...]
// It also writes OUT_DIR.probe_obs.f32 (64 raw observations, float32) and,
// for a raw policy state, OUT_DIR.probe_actions.f32 (the checkpoint's
// actions for them, by the loader `dtd3 eval` uses), so a test can compare
// another path's actions with the C++ forward.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/env/uav_env.h"
#include "common/nn/policy.h"
#include "common/policy/state_dim.h"
#include "learner/checkpoint.h"
#include "learner/test_checkpoint.h"

namespace {

bool WriteFloats(const std::string& path, const std::vector<float>& v) {
  FILE* f = std::fopen(path.c_str(), "wb");
  const bool ok = f != nullptr && std::fwrite(v.data(), sizeof(float), v.size(), f) == v.size();
  if (f != nullptr) std::fclose(f);
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace dtd3;  // NOLINT
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR [path=value ...]\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  try {
    const config::Config cfg = config::LoadConfig("", std::vector<std::string>(argv + 2, argv + argc));
    std::vector<float> obs;
    if (const util::Status st = learner::WriteTestCheckpoint(dir, cfg, 20, &obs); !st.ok()) {
      std::fprintf(stderr, "checkpoint: %s\n", st.ToString().c_str());
      return 1;
    }
    bool ok = WriteFloats(dir + ".probe_obs.f32", obs);
    if (policy::PolicyStateDim(cfg) == env::ObservationDim(cfg.env())) {
      nn::SetTorchThreads(1);
      auto network = learner::LoadPolicyFromCheckpoint(dir);
      if (!network.ok()) {
        std::fprintf(stderr, "load: %s\n", network.status().ToString().c_str());
        return 1;
      }
      std::vector<float> actions(learner::kTestCheckpointBatch * env::kActDim);
      (*network)->Forward(obs.data(), learner::kTestCheckpointBatch, actions.data());
      ok = ok && WriteFloats(dir + ".probe_actions.f32", actions);
    }
    if (!ok) {
      std::fprintf(stderr, "cannot write the probe files beside %s\n", dir.c_str());
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  return 0;
}
