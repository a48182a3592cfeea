// The layout of transitions in the replay core: (s, a, r, c, s', terminated,
// truncated) plus metadata (actor id, policy version), as struct-of-arrays
// views over contiguous caller memory. The table copies from and into these
// views; it never keeps a pointer to them after a call returns.
//
//   obs[size * obs_dim]  action[size * act_dim]  reward[size]  cost[size]
//   next_obs[size * obs_dim]  terminated[size]  truncated[size]  (0 or 1)
//   actor_id[size]  policy_version[size]
//
// TransitionBatch owns such arrays (tests, the service's receive and send
// buffers); allocate one per stream and reuse it.
#ifndef DTD3_REPLAY_SERVER_TRANSITION_H_
#define DTD3_REPLAY_SERVER_TRANSITION_H_

#include <cstdint>
#include <vector>

#include "common/dds/transition_fields.h"
#include "replay_server/status.h"

namespace dtd3::replay {

struct TransitionShape {
  int obs_dim = 0;  // > 0
  int act_dim = 0;  // > 0: the action row (with the teacher block, if any)
  bool operator==(const TransitionShape& o) const { return obs_dim == o.obs_dim && act_dim == o.act_dim; }
  // Values of a field of this width per transition.
  int64_t Width(dds::FieldWidth w) const { return dds::WidthOf(w, obs_dim, act_dim); }
  // Bytes one stored transition takes in the table.
  int64_t BytesPerTransition() const;
};

// The views and the owning batch have one member per stored field
// (DTD3_TRANSITION_STORED_FIELDS, common/dds/transition_fields.h): obs,
// action, reward, cost, next_obs, terminated, truncated, actor_id,
// policy_version.

// Read-only view of `size` transitions.
struct TransitionSpan {
  int64_t size = 0;
  TransitionShape shape;
#define DTD3_X(name, type, width) const type* name = nullptr;
  DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X
};

// Writable view of `size` transitions (sample output).
struct MutableTransitionSpan {
  int64_t size = 0;
  TransitionShape shape;
#define DTD3_X(name, type, width) type* name = nullptr;
  DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X
};

// Outside-input checks, O(size * dims). ok, or kInvalidArgument naming the
// first bad value ("transitions[3].next_obs[7] (nan) must be finite").
// Pointers must be non-null when size > 0; flags must be 0 or 1.
Status ValidateTransitions(const TransitionSpan& span, const TransitionShape& expected);
// Shape match and non-null pointers ("out.obs is null").
Status ValidateOutput(const MutableTransitionSpan& span, const TransitionShape& expected);

// Owning struct-of-arrays storage for `size` transitions, zero-filled.
class TransitionBatch {
 public:
  TransitionBatch() = default;
  TransitionBatch(int64_t size, TransitionShape shape);

  int64_t size() const { return size_; }
  const TransitionShape& shape() const { return shape_; }

  TransitionSpan Span() const;
  MutableTransitionSpan MutableSpan();

#define DTD3_X(name, type, width) std::vector<type> name;
  DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X

 private:
  int64_t size_ = 0;
  TransitionShape shape_;
};

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_TRANSITION_H_
