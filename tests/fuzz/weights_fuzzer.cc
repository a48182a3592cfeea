// fuzz_weights: one Weights payload through the actor's checks
// (actor_service.cc PollWeights): the version gate (actor/
// weights_version_gate.h) of an actor running (incarnation 10, version 5),
// then the bundle check (actor/weights_bundle.h) for a 16-parameter policy
// and an 8-parameter online-trained ATREM, then the copies the actor makes.
// Contracts: only a bundle with exactly one policy and one atrem part of
// these layouts and sizes, all finite, is applied; a refusal always says
// why; the gate applies only a newer version.
#include <cmath>
#include <cstring>
#include <vector>

#include "actor/weights_bundle.h"
#include "actor/weights_version_gate.h"
#include "idl/dds/wirePubSubTypes.h"
#include "tests/fuzz/fuzz_common.h"

using namespace dtd3;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wire::Weights w;
  if (!fuzz::DecodeCdr<wire::WeightsPubSubType>(data, size, &w)) return 0;
  actor::WeightsVersionGate gate;
  gate.Applied(fuzz::kFuzzPolicyIncarnation, fuzz::kFuzzPolicyVersion, 0.0);
  const actor::WeightsVersionGate::Decision d = gate.Offer(w.incarnation(), w.version(), 1.0);
  if (d != actor::WeightsVersionGate::Decision::kApply) {
    DTD3_FUZZ_ASSERT(d != actor::WeightsVersionGate::Decision::kFollowBack);  // one offer is never a live stream
    DTD3_FUZZ_ASSERT(w.incarnation() < fuzz::kFuzzPolicyIncarnation ||
                     (w.incarnation() == fuzz::kFuzzPolicyIncarnation && w.version() <= fuzz::kFuzzPolicyVersion));
  } else {
    DTD3_FUZZ_ASSERT(w.incarnation() > fuzz::kFuzzPolicyIncarnation ||
                     (w.incarnation() == fuzz::kFuzzPolicyIncarnation && w.version() > fuzz::kFuzzPolicyVersion));
  }
  actor::BundleExpectation expected;
  expected.policy_layout_hash = fuzz::kFuzzPolicyHash;
  expected.policy_floats = fuzz::kFuzzPolicyFloats;
  expected.atrem_layout_hash = fuzz::kFuzzAtremHash;
  expected.atrem_floats = fuzz::kFuzzAtremFloats;
  expected.atrem_online = true;
  actor::BundleParts parts;
  if (!actor::CheckWeightsBundle(w, expected, &parts).ok()) return 0;
  DTD3_FUZZ_ASSERT(parts.policy != nullptr && parts.atrem != nullptr);
  DTD3_FUZZ_ASSERT(parts.policy->name() == "policy" && parts.atrem->name() == "atrem");
  DTD3_FUZZ_ASSERT(parts.policy->layout_hash() == fuzz::kFuzzPolicyHash);
  DTD3_FUZZ_ASSERT(parts.atrem->layout_hash() == fuzz::kFuzzAtremHash);
  DTD3_FUZZ_ASSERT(parts.policy->params().size() == fuzz::kFuzzPolicyFloats);
  DTD3_FUZZ_ASSERT(parts.atrem->params().size() == fuzz::kFuzzAtremFloats);
  std::vector<float> policy(fuzz::kFuzzPolicyFloats), atrem(fuzz::kFuzzAtremFloats);  // what the loads copy into
  std::memcpy(policy.data(), parts.policy->params().data(), policy.size() * sizeof(float));
  std::memcpy(atrem.data(), parts.atrem->params().data(), atrem.size() * sizeof(float));
  for (float p : policy) DTD3_FUZZ_ASSERT(std::isfinite(p));
  for (float p : atrem) DTD3_FUZZ_ASSERT(std::isfinite(p));
  return 0;
}
