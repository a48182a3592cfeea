// fuzz_priority_update: one PriorityUpdate payload through the replay
// server's path (replay_service.cc SampleLoop): CDR decode, the shape
// check, then Table::UpdatePriorities on a prioritized table whose keys the
// message may or may not name (the keys of its 16 items are 1000..1015).
// Contracts: a rejected update changes no priority; after any update the
// table still samples, with finite importance weights in [0, 1].
#include <chrono>
#include <cmath>
#include <vector>

#include "common/dds/wire_checks.h"
#include "idl/dds/wirePubSubTypes.h"
#include "replay_server/replay_config.h"
#include "replay_server/table.h"
#include "tests/fuzz/fuzz_common.h"

using namespace dtd3;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wire::PriorityUpdate u;
  if (!fuzz::DecodeCdr<wire::PriorityUpdatePubSubType>(data, size, &u)) return 0;
  const dds::TransitionLayout layout = fuzz::FuzzLayout();
  if (!dds::PriorityUpdateShapeOk(u, layout.Hash())) return 0;

  // Fresh per input, so a crash reproduces from its input alone.
  replay::Table table(replay::TablePartsFrom(fuzz::FuzzReplayConfig(config::ReplayConfig::PRIORITIZED)),
                      replay::TransitionShape{4, 2}, replay::TableOptions{false, 1000});
  replay::TransitionBatch items(16, table.shape());
  DTD3_FUZZ_ASSERT(table.InsertBatch(items.Span(), nullptr, std::chrono::nanoseconds(0), nullptr).ok());
  const double max_before = table.Stats().max_priority;

  std::vector<double> td(u.td_errors().begin(), u.td_errors().end());
  int64_t stale = 0;
  const replay::Status s = table.UpdatePriorities(u.keys().data(), td.data(), static_cast<int64_t>(td.size()), &stale);
  if (!s.ok()) DTD3_FUZZ_ASSERT(table.Stats().max_priority == max_before);
  DTD3_FUZZ_ASSERT(stale >= 0 && stale <= static_cast<int64_t>(td.size()));

  replay::SampleBuffers buffers(8, table.shape());
  DTD3_FUZZ_ASSERT(table.SampleBatch(8, std::chrono::nanoseconds(0), buffers.Output()).ok());
  for (float w : buffers.weights) DTD3_FUZZ_ASSERT(std::isfinite(w) && w >= 0.0f && w <= 1.0f);
  return 0;
}
