#include "replay_server/transition.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace dtd3::replay {

namespace {

// Index of the first non-finite value in x[0, n), or -1. Branch-free inner
// loop so the compiler vectorises it (this runs on every inserted batch).
int64_t FirstNonFinite(const float* x, int64_t n) {
  constexpr int64_t kBlock = 256;
  for (int64_t begin = 0; begin < n; begin += kBlock) {
    const int64_t end = std::min(n, begin + kBlock);
    bool bad = false;
    for (int64_t i = begin; i < end; ++i) bad |= !(std::fabs(x[i]) <= 3.4028234663852886e38f);
    if (bad) {
      for (int64_t i = begin; i < end; ++i) {
        if (!std::isfinite(x[i])) return i;
      }
    }
  }
  return -1;
}

Status CheckFloats(const float* x, int64_t size, int dim, const char* field) {
  const int64_t bad = FirstNonFinite(x, size * dim);
  if (bad < 0) return Status::Ok();
  std::ostringstream os;
  os << "transitions[" << bad / dim << "]." << field;
  if (dim > 1) os << "[" << bad % dim << "]";
  os << " (" << x[bad] << ") must be finite";
  return Status::InvalidArgument(os.str());
}

Status CheckFlags(const uint8_t* x, int64_t size, const char* field) {
  for (int64_t i = 0; i < size; ++i) {
    if (x[i] > 1) {
      return Status::InvalidArgument("transitions[" + std::to_string(i) + "]." + field + " (" + std::to_string(x[i]) +
                                     ") must be 0 or 1");
    }
  }
  return Status::Ok();
}

Status CheckShape(const TransitionShape& got, const TransitionShape& expected, const char* what) {
  if (got == expected) return Status::Ok();
  std::ostringstream os;
  os << what << " shape (obs_dim " << got.obs_dim << ", act_dim " << got.act_dim << ") must equal the table's (obs_dim "
     << expected.obs_dim << ", act_dim " << expected.act_dim << ")";
  return Status::InvalidArgument(os.str());
}

}  // namespace

int64_t TransitionShape::BytesPerTransition() const {
  return static_cast<int64_t>(sizeof(float)) * (2 * obs_dim + act_dim + 2) + 2 * sizeof(uint8_t) + sizeof(int32_t) +
         sizeof(int64_t);
}

Status ValidateTransitions(const TransitionSpan& s, const TransitionShape& expected) {
  if (Status st = CheckShape(s.shape, expected, "transitions"); !st.ok()) return st;
  if (s.size < 0) return Status::InvalidArgument("transitions size (" + std::to_string(s.size) + ") must be >= 0");
  if (s.size == 0) return Status::Ok();
  if (!s.obs || !s.action || !s.reward || !s.cost || !s.next_obs || !s.terminated || !s.truncated || !s.actor_id ||
      !s.policy_version) {
    return Status::InvalidArgument("transitions: every array must be non-null");
  }
  const int od = expected.obs_dim, ad = expected.act_dim;
  for (Status st : {CheckFloats(s.obs, s.size, od, "obs"), CheckFloats(s.action, s.size, ad, "action"),
                    CheckFloats(s.reward, s.size, 1, "reward"), CheckFloats(s.cost, s.size, 1, "cost"),
                    CheckFloats(s.next_obs, s.size, od, "next_obs"), CheckFlags(s.terminated, s.size, "terminated"),
                    CheckFlags(s.truncated, s.size, "truncated")}) {
    if (!st.ok()) return st;
  }
  return Status::Ok();
}

Status ValidateOutput(const MutableTransitionSpan& s, const TransitionShape& expected) {
  if (Status st = CheckShape(s.shape, expected, "output"); !st.ok()) return st;
  if (!s.obs || !s.action || !s.reward || !s.cost || !s.next_obs || !s.terminated || !s.truncated || !s.actor_id ||
      !s.policy_version) {
    return Status::InvalidArgument("output: every array must be non-null");
  }
  return Status::Ok();
}

TransitionBatch::TransitionBatch(int64_t size, TransitionShape shape)
    : obs(size * shape.obs_dim),
      action(size * shape.act_dim),
      reward(size),
      cost(size),
      next_obs(size * shape.obs_dim),
      terminated(size),
      truncated(size),
      actor_id(size),
      policy_version(size),
      size_(size),
      shape_(shape) {}

TransitionSpan TransitionBatch::Span() const {
  return {size_,
          shape_,
          obs.data(),
          action.data(),
          reward.data(),
          cost.data(),
          next_obs.data(),
          terminated.data(),
          truncated.data(),
          actor_id.data(),
          policy_version.data()};
}

MutableTransitionSpan TransitionBatch::MutableSpan() {
  return {size_,
          shape_,
          obs.data(),
          action.data(),
          reward.data(),
          cost.data(),
          next_obs.data(),
          terminated.data(),
          truncated.data(),
          actor_id.data(),
          policy_version.data()};
}

}  // namespace dtd3::replay
