// fuzz_sample_request: one SampleRequest payload through the replay
// server's sampling path (replay_service.cc SampleLoop): CDR decode, the
// layout and batch-size checks, then a sample of that size from a table of
// 40 items into buffers sized as the service sizes them.
// Contracts: an accepted request is served in full, keys are live, the
// importance weights are in [0, 1].
#include <chrono>
#include <cmath>
#include <vector>

#include "common/dds/wire_checks.h"
#include "idl/dds/wirePubSubTypes.h"
#include "replay_server/replay_config.h"
#include "replay_server/table.h"
#include "tests/fuzz/fuzz_common.h"

using namespace dtd3;

namespace {

// A prioritized table holding 40 items (built once; sampling changes only
// its counters and RNG, which the contracts do not depend on).
replay::Table& FilledTable() {
  static replay::Table* table = [] {
    auto* t = new replay::Table(replay::TablePartsFrom(fuzz::FuzzReplayConfig(config::ReplayConfig::PRIORITIZED)),
                                replay::TransitionShape{4, 2});
    replay::TransitionBatch items(40, t->shape());
    for (size_t i = 0; i < items.obs.size(); ++i) items.obs[i] = static_cast<float>(i);
    if (!t->InsertBatch(items.Span(), nullptr, std::chrono::nanoseconds(0), nullptr).ok()) std::abort();
    return t;
  }();
  return *table;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  wire::SampleRequest r;
  if (!fuzz::DecodeCdr<wire::SampleRequestPubSubType>(data, size, &r)) return 0;
  const dds::TransitionLayout layout = fuzz::FuzzLayout();
  if (!dds::SampleRequestLayoutOk(r, layout.Hash())) return 0;
  const int64_t b = r.batch_size();
  if (!dds::SampleBatchSizeOk(b)) return 0;
  replay::Table& table = FilledTable();
  replay::SampleBuffers buffers(b, table.shape());
  const replay::Status s = table.SampleBatch(b, std::chrono::nanoseconds(0), buffers.Output());
  DTD3_FUZZ_ASSERT(s.ok());
  for (int64_t i = 0; i < b; ++i) {
    DTD3_FUZZ_ASSERT(table.Contains(buffers.keys[i]));
    DTD3_FUZZ_ASSERT(std::isfinite(buffers.weights[i]) && buffers.weights[i] >= 0.0f && buffers.weights[i] <= 1.0f);
  }
  return 0;
}
