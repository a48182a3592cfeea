// The replay core's views over a wire batch's blocks, without a copy: the
// one place that maps the struct-of-arrays blocks (dds::TransitionLayout,
// after the field list in common/dds/transition_fields.h) onto
// TransitionSpan / MutableTransitionSpan. Used by the replay service's
// ingest (a received TransitionBatch) and its answers (a SampleBatch being
// filled), and by the transition-batch fuzzer, so the fuzzer exercises the
// mapping the server runs.
#ifndef DTD3_REPLAY_SERVER_BATCH_SPAN_H_
#define DTD3_REPLAY_SERVER_BATCH_SPAN_H_

#include <cstdint>
#include <type_traits>

#include "common/dds/layout.h"
#include "idl/dds/wire.h"
#include "replay_server/transition.h"

namespace dtd3::replay {

// Points every batch field of `span` (a TransitionSpan or a
// MutableTransitionSpan) at its block in `data` (float fields) or `flags`
// (flag fields) of a batch of `n` in `layout`; sets size and shape. The
// metadata fields (actor_id, policy_version) are left to the caller.
template <typename Span, typename Float, typename Flag>
void BindBatchBlocks(Span* span, const dds::TransitionLayout& layout, const TransitionShape& shape, size_t n,
                     Float* data, Flag* flags) {
  span->size = static_cast<int64_t>(n);
  span->shape = shape;
#define DTD3_X(name, type, width)                                                  \
  if constexpr (std::is_same_v<type, uint8_t>) {                                   \
    span->name = flags + layout.Block(dds::Field::name, n);                        \
  } else {                                                                         \
    span->name = data + layout.Block(dds::Field::name, n);                         \
  }
  DTD3_TRANSITION_FIELDS(DTD3_X)
#undef DTD3_X
}

// `m` must have passed dds::CheckTransitionBatchShape against `layout`;
// `actor_ids` and `versions` hold m.count() values each. The span borrows
// all of them.
inline TransitionSpan SpanOfBatch(const wire::TransitionBatch& m, const dds::TransitionLayout& layout,
                                  const TransitionShape& shape, const int32_t* actor_ids, const int64_t* versions) {
  TransitionSpan span;
  BindBatchBlocks(&span, layout, shape, m.count(), m.data().data(), m.flags().data());
  span.actor_id = actor_ids;
  span.policy_version = versions;
  return span;
}

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_BATCH_SPAN_H_
