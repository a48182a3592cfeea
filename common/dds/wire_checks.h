// The checks a role applies to a message it takes off the network, before
// it trusts any field (idl/wire.idl). One pure function per message kind,
// so the services, their unit tests and the fuzz targets (tests/fuzz/) run
// the same code. Nothing here logs or counts: the caller does, by the
// verdict. Transport-free apart from the generated message types.
//
// What is checked where:
//   TransitionBatch  CheckTransitionBatchShape (layout hash, dimensions,
//                    sizes) here; then the replay server's SequenceTracker
//                    (seq_no) and Table::InsertBatch (NaN/Inf, flags).
//   SampleRequest    SampleRequestLayoutOk on arrival; SampleBatchSizeOk
//                    when it is served.
//   PriorityUpdate   PriorityUpdateShapeOk here; then
//                    Table::UpdatePriorities (keys, finite td_errors).
//   Weights          see actor/weights_bundle.h and actor/weights_version_gate.h.
//   EpisodeReport    EpisodeReportOk (version tag, bounded cost >= 0 and return).
//   InsertCredit     InsertCreditOk (version tag).
//   Status           StatusIsOurs (role, one-line JSON object), and
//                    SanitizeHost before a host name is written anywhere
//                    (StatusMetricsLine, launch's metrics.jsonl line).
#ifndef DTD3_COMMON_DDS_WIRE_CHECKS_H_
#define DTD3_COMMON_DDS_WIRE_CHECKS_H_

#include <cstddef>
#include <cstdint>
#include <string>

#include "common/dds/layout.h"
#include "idl/dds/wire.h"

namespace dtd3::dds {

// ---- TransitionBatch (actors -> replay server) -------------------------

enum class BatchShape { kOk, kLayoutHash, kDimensions, kSize };

struct BatchShapeCheck {
  BatchShape verdict = BatchShape::kOk;
  std::string detail;  // set when rejected: "actor 3 dims (29, 2) != (44, 2)"
  bool ok() const { return verdict == BatchShape::kOk; }
};

// A batch the replay server may read in place: its hash and dimensions are
// `layout`'s, 1 <= count <= capacity, and `data` / `flags` hold exactly
// count * floats_per_item() floats and count * kFlagsPerItem octets.
// The values themselves are not looked at (Table::InsertBatch does that).
BatchShapeCheck CheckTransitionBatchShape(const wire::TransitionBatch& m, const TransitionLayout& layout,
                                          int64_t capacity);

// ---- SampleRequest and PriorityUpdate (learner -> replay server) -------

// Largest sample batch the replay server serves.
inline constexpr int64_t kMaxSampleBatch = 65536;

inline bool SampleRequestLayoutOk(const wire::SampleRequest& r, uint64_t layout_hash) {
  return r.layout_hash() == layout_hash;
}
inline bool SampleBatchSizeOk(int64_t batch_size) { return batch_size >= 1 && batch_size <= kMaxSampleBatch; }

// Hash matches and there is one td_error per key (the keys are checked by
// the table: unknown or evicted ones are stale, not errors).
inline bool PriorityUpdateShapeOk(const wire::PriorityUpdate& u, uint64_t layout_hash) {
  return u.layout_hash() == layout_hash && u.keys().size() == u.td_errors().size();
}

// ---- Weights (learner -> actors): the bundle check is the actor's own,
// actor/weights_bundle.h (parts) and actor/weights_version_gate.h (order).

// ---- EpisodeReport (actors -> learner), InsertCredit (replay -> actors) --

// Largest |episode_return| and episode_cost taken: far above what an episode
// can produce, small enough that the learner's sums over episodes stay
// finite. Equal to learner::LagrangeMultiplier::kMaxEpisodeCost, which must
// never see a report this check let through.
inline constexpr double kMaxEpisodeMagnitude = 1e12;
// kEpisodeReportVersion, episode_cost in [0, kMaxEpisodeMagnitude] and
// |episode_return| <= kMaxEpisodeMagnitude (so both finite).
bool EpisodeReportOk(const wire::EpisodeReport& e);
// kInsertCreditVersion; any other is a foreign or newer format.
inline bool InsertCreditOk(const wire::InsertCredit& c) { return c.layout_hash() == kInsertCreditVersion; }

// ---- Status (every role -> launch, monitor) ----------------------------

// "actor", "learner" or "replay" (what dtd3 monitor accepts).
bool KnownStatusRole(const std::string& role);
// A status of one of our roles ("actor", "learner", "replay") whose json is
// one line holding one object ("{...}", no newline), so it can be copied
// verbatim into metrics.jsonl. The JSON inside is not parsed.
bool StatusIsOurs(const wire::Status& s);
// `host` with every character other than [A-Za-z0-9.-] replaced by '_'.
std::string SanitizeHost(const std::string& host);
// The metrics.jsonl line `dtd3 launch` writes for a status that passed
// StatusIsOurs: {"time_ns":..,"role":"..","id":..,"host":"<sanitised>",
// "pid":..,"incarnation":..,"seq_no":..,"status":<json>} and one '\n'.
std::string StatusMetricsLine(const wire::Status& s);

}  // namespace dtd3::dds

#endif  // DTD3_COMMON_DDS_WIRE_CHECKS_H_
