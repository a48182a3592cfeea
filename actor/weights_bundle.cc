#include "actor/weights_bundle.h"

#include <cmath>
#include <string>
#include <utility>

namespace dtd3::actor {
namespace {

std::string CheckPart(const wire::WeightsPart& part, uint64_t layout_hash, size_t floats) {
  if (part.layout_hash() != layout_hash) {
    return part.name() + " part: layout hash " + std::to_string(part.layout_hash()) +
           " != " + std::to_string(layout_hash);
  }
  if (part.params().size() != floats) {
    return part.name() + " part: " + std::to_string(part.params().size()) + " parameters != " + std::to_string(floats);
  }
  for (float v : part.params()) {
    if (!std::isfinite(v)) return part.name() + " part: non-finite parameter";
  }
  return "";
}

std::string BundleProblem(const wire::Weights& bundle, const BundleExpectation& expected, BundleParts* parts) {
  *parts = BundleParts{};
  for (const wire::WeightsPart& part : bundle.parts()) {
    if (part.name() == kPolicyPart) {
      if (parts->policy != nullptr) return "two policy parts";
      parts->policy = &part;
    } else if (part.name() == kAtremPart) {
      if (parts->atrem != nullptr) return "two atrem parts";
      if (expected.atrem_layout_hash == 0) return "an atrem part, but this actor runs no ATREM";
      parts->atrem = &part;
    } else {
      return "unknown part '" + part.name().substr(0, 64) + "'";
    }
  }
  if (parts->policy == nullptr) return "no policy part";
  if (expected.atrem_online && parts->atrem == nullptr) return "no atrem part (the learner trains ATREM online)";
  std::string why = CheckPart(*parts->policy, expected.policy_layout_hash, expected.policy_floats);
  if (why.empty() && parts->atrem != nullptr) {
    why = CheckPart(*parts->atrem, expected.atrem_layout_hash, expected.atrem_floats);
  }
  return why;
}

}  // namespace

util::Status CheckWeightsBundle(const wire::Weights& bundle, const BundleExpectation& expected, BundleParts* parts) {
  std::string problem = BundleProblem(bundle, expected, parts);
  return problem.empty() ? util::Status::Ok() : util::Status::InvalidArgument(std::move(problem));
}

}  // namespace dtd3::actor
