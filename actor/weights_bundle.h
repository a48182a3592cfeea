// CheckWeightsBundle: whether an actor may apply a received weights bundle
// (idl/wire.idl Weights; docs/PERCEPTION.md, "The model bundle"). Pure and
// transport-free: the actor service decides version order (incarnation,
// counter) itself and calls this for a bundle newer than its own.
//
// A bundle may be applied when
//   - it has exactly one part named "policy", of the actor's policy layout
//     hash and parameter count;
//   - it has an "atrem" part exactly when the actor runs a learner-trained
//     ATREM (expected.atrem_layout_hash != 0 and expected.atrem_online),
//     or optionally when the actor runs a fixed ATREM (it is then applied
//     too); of the actor's ATREM layout hash and parameter count;
//   - it has no other part, no part twice, and every parameter is finite.
// Otherwise the whole bundle is refused (no part is applied), so a policy
// never runs with a predictor of another bundle version.
#ifndef DTD3_ACTOR_WEIGHTS_BUNDLE_H_
#define DTD3_ACTOR_WEIGHTS_BUNDLE_H_

#include <cstddef>
#include <cstdint>
#include <string>

#include "common/util/status.h"
#include "idl/dds/wire.h"

namespace dtd3::actor {

inline constexpr const char* kPolicyPart = "policy";
inline constexpr const char* kAtremPart = "atrem";

struct BundleExpectation {
  uint64_t policy_layout_hash = 0;
  size_t policy_floats = 0;
  uint64_t atrem_layout_hash = 0;  // 0: the actor runs no ATREM
  size_t atrem_floats = 0;
  bool atrem_online = false;  // the learner trains ATREM: its part is required
};

struct BundleParts {
  const wire::WeightsPart* policy = nullptr;
  const wire::WeightsPart* atrem = nullptr;  // null: keep the ATREM the actor has
};

// Returns ok and points `parts` into `bundle` when it may be applied, else
// kInvalidArgument with the reason (e.g. "policy part: layout hash 1 !=
// 2"); `parts` is then unspecified.
util::Status CheckWeightsBundle(const wire::Weights& bundle, const BundleExpectation& expected, BundleParts* parts);

}  // namespace dtd3::actor

#endif  // DTD3_ACTOR_WEIGHTS_BUNDLE_H_
