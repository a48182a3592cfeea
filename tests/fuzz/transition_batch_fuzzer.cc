// fuzz_transition_batch: one TransitionBatch payload through everything the
// replay server does with it (replay_service.cc Ingest): CDR decode, the
// shape check, the sequence check against a known sender, the insert into
// a table with the value checks, then a sample of what was stored.
// Contracts: nothing but a well-formed batch is stored; a stored batch
// moves its sender's sequence state; a sample reads only finite values.
#include <chrono>
#include <cmath>
#include <vector>

#include "common/dds/wire_checks.h"
#include "idl/dds/wirePubSubTypes.h"
#include "replay_server/batch_span.h"
#include "replay_server/replay_config.h"
#include "replay_server/sequence_tracker.h"
#include "replay_server/table.h"
#include "tests/fuzz/fuzz_common.h"

using namespace dtd3;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wire::TransitionBatch m;
  if (!fuzz::DecodeCdr<wire::TransitionBatchPubSubType>(data, size, &m)) return 0;
  const dds::TransitionLayout layout = fuzz::FuzzLayout();
  const dds::BatchShapeCheck shape = dds::CheckTransitionBatchShape(m, layout, fuzz::kFuzzCapacity);
  if (!shape.ok()) {
    DTD3_FUZZ_ASSERT(!shape.detail.empty());
    return 0;
  }
  const size_t n = m.count();
  DTD3_FUZZ_ASSERT(m.data().size() == n * layout.floats_per_item());

  replay::SequenceTracker sequences;
  sequences.Commit(1, 7, 5);  // actor 1, incarnation 7 has sent batch 5
  const auto seq = sequences.Check(m.actor_id(), m.incarnation(), m.seq_no());
  if (seq.rejected()) return 0;

  replay::Table table(replay::TablePartsFrom(fuzz::FuzzReplayConfig(config::ReplayConfig::PRIORITIZED)),
                      replay::TransitionShape{4, 2});
  std::vector<int32_t> actor_ids(n, static_cast<int32_t>(m.actor_id()));
  std::vector<int64_t> versions(n, static_cast<int64_t>(m.policy_version()));
  const replay::TransitionSpan span =
      replay::SpanOfBatch(m, layout, table.shape(), actor_ids.data(), versions.data());
  bool committed = false;
  const replay::Status s = table.InsertBatch(span, nullptr, std::chrono::nanoseconds(0), nullptr, [&] {
    sequences.Commit(m.actor_id(), m.incarnation(), m.seq_no());
    committed = true;
  });
  DTD3_FUZZ_ASSERT(s.ok() == committed);
  if (!s.ok()) {
    DTD3_FUZZ_ASSERT(table.Stats().size == 0);
    return 0;
  }
  DTD3_FUZZ_ASSERT(table.Stats().size == static_cast<int64_t>(n));
  DTD3_FUZZ_ASSERT(sequences.Check(m.actor_id(), m.incarnation(), m.seq_no()).rejected());

  replay::SampleBuffers buffers(8, table.shape());
  const replay::Status ss = table.SampleBatch(8, std::chrono::nanoseconds(0), buffers.Output());
  DTD3_FUZZ_ASSERT(ss.ok());
  for (float v : buffers.transitions.obs) DTD3_FUZZ_ASSERT(std::isfinite(v));
  for (float w : buffers.weights) DTD3_FUZZ_ASSERT(std::isfinite(w) && w >= 0.0f && w <= 1.0f);
  return 0;
}
