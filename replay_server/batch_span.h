// The TransitionSpan over a received wire::TransitionBatch, without a copy:
// the one place that maps the batch's struct-of-arrays blocks
// (dds::TransitionLayout) onto the table's view. Used by the replay
// service's ingest and by the transition-batch fuzzer, so the fuzzer
// exercises the mapping the server runs.
#ifndef DTD3_REPLAY_SERVER_BATCH_SPAN_H_
#define DTD3_REPLAY_SERVER_BATCH_SPAN_H_

#include <cstdint>

#include "common/dds/layout.h"
#include "idl/dds/wire.h"
#include "replay_server/transition.h"

namespace dtd3::replay {

// `m` must have passed dds::CheckTransitionBatchShape against `layout`;
// `actor_ids` and `versions` hold m.count() values each. The span borrows
// all of them.
inline TransitionSpan SpanOfBatch(const wire::TransitionBatch& m, const dds::TransitionLayout& layout,
                                  const TransitionShape& shape, const int32_t* actor_ids, const int64_t* versions) {
  const size_t n = m.count();
  const float* d = m.data().data();
  const uint8_t* f = m.flags().data();
  TransitionSpan span;
  span.size = static_cast<int64_t>(n);
  span.shape = shape;
  span.obs = d + layout.obs(n);
  span.action = d + layout.act(n);
  span.reward = d + layout.reward(n);
  span.cost = d + layout.cost(n);
  span.next_obs = d + layout.next_obs(n);
  span.terminated = f + layout.terminated(n);
  span.truncated = f + layout.truncated(n);
  span.actor_id = actor_ids;
  span.policy_version = versions;
  return span;
}

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_BATCH_SPAN_H_
