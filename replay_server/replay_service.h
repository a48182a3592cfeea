// ReplayService: the DDS face of one replay table (`dtd3 replay`).
//
//   <ns>/transitions     (actors -> here)   TransitionBatch, validated, inserted
//   <ns>/sample_requests (learner -> here)  SampleRequest, queued in order
//   <ns>/sample_batches  (here -> learner)  SampleBatch, when the rate limiter allows
//   <ns>/priorities      (learner -> here)  PriorityUpdate, applied by key
//   <ns>/status          (here -> monitor)  counters, every status period
//
// Every incoming batch is stored or rejected with a counted reason
// (layout hash, dimensions, size, non-finite value, sequence number) and a
// rate-limited warning; nothing is dropped silently, nothing crashes.
// Threads: one ingest thread (transitions), one sampling thread (requests
// and priorities), and the caller's thread for status; all owned, joined
// by Run before it returns.
#ifndef DTD3_REPLAY_SERVER_REPLAY_SERVICE_H_
#define DTD3_REPLAY_SERVER_REPLAY_SERVICE_H_

#include "idl/config.pb.h"

namespace dtd3::replay {

// Serves until util::StopRequested(). Returns a process exit status.
// `obs_dim` is the transition observation size this run stores.
int RunReplayService(const config::Config& config, int obs_dim);

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_REPLAY_SERVICE_H_
