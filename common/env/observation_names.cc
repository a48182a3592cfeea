#include "common/env/observation_names.h"

#include "common/env/types.h"
#include "common/env/uav_env.h"
#include "common/util/check.h"

namespace dtd3::env {
namespace {

void Xy(const std::string& stem, std::vector<std::string>* out) {
  out->push_back(stem + "_x");
  out->push_back(stem + "_y");
}

}  // namespace

std::vector<std::string> ObservationNames(const config::EnvConfig& env) {
  std::vector<std::string> n;
  Xy("uav_pos", &n);
  Xy("uav_vel", &n);
  Xy("goal_pos", &n);
  n.push_back("goal_dist");
  Xy("goal_dir", &n);
  for (int i = 0; i < kStaticSlots; ++i) Xy("static" + std::to_string(i) + "_rel", &n);
  for (int j = 0; j < kDynamicSlots; ++j) Xy("threat" + std::to_string(j) + "_rel", &n);
  Xy("nearest_threat_vel", &n);
  Xy("nearest_threat_acc", &n);
  const int dim = ObservationDim(env);
  if (dim > kObsDim) {
    n.push_back("heading_cos");
    n.push_back("heading_sin");
    for (int i = 0; i < kStaticSlots; ++i) n.push_back("static" + std::to_string(i) + "_radius");
  }
  if (dim > kObsDimWithHeadingAndRadii) {
    Xy("ego_goal_dir", &n);
    Xy("ego_vel", &n);
    for (int i = 0; i < kStaticSlots; ++i) {
      const std::string s = "ego_static" + std::to_string(i);
      Xy(s + "_bearing", &n);
      n.push_back(s + "_proximity");
    }
    for (int j = 0; j < kDynamicSlots; ++j) {
      const std::string t = "ego_threat" + std::to_string(j);
      Xy(t + "_bearing", &n);
      n.push_back(t + "_proximity");
      Xy(t + "_rel_vel", &n);
    }
  }
  DTD3_CHECK(static_cast<int>(n.size()) == dim) << "observation names: " << n.size() << " for " << dim << " values";
  return n;
}

std::vector<std::string> PolicyStateNames(const config::EnvConfig& env, bool fused) {
  std::vector<std::string> n = ObservationNames(env);
  if (!fused) return n;
  for (int j = 0; j < kDynamicSlots; ++j) Xy("threat" + std::to_string(j) + "_future", &n);
  for (int j = 0; j < kDynamicSlots; ++j) n.push_back("threat" + std::to_string(j) + "_future_confidence");
  return n;
}

}  // namespace dtd3::env
