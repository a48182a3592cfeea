// LearnerService: the DDS face of one agent (`dtd3 learner`).
//
//   <ns>/sample_requests (here -> replay)   request_id, batch size; several in flight
//   <ns>/sample_batches  (replay -> here)   keys, IS weights, transitions
//   <ns>/priorities      (here -> replay)   keys, |TD error| (prioritized replay)
//   <ns>/weights         (here -> actors)   every learner.publish_every_updates
//   <ns>/episodes        (actors -> here)   running episode statistics, and
//                                           Agent::OnEpisode (a constrained agent's multiplier)
//   <ns>/status          (here -> monitor)  updates/s, busy fraction, losses, and
//                                           every named metric the agent reports
//
// An episode report with a negative or non-finite cost or return is
// rejected and counted. Rewards are passed to the agent raw (it applies
// agent.reward_scale).
// A batch with the wrong layout hash, dimensions, size, or an unknown
// request id is rejected and counted. Requests unanswered for 30 s are
// re-issued (the replay server restarted). A checkpoint is written
// atomically every learner.checkpoint_every_s and on exit, to
// <run_dir>/checkpoint; the learner resumes from it when it exists.
// Runs in the caller's thread until stopped or run.budget_updates updates.
// A public class (LearnerService, below), so tests and other programs build
// it from their own parts and run it in-process (learner_service_test.cc).
#ifndef DTD3_LEARNER_LEARNER_SERVICE_H_
#define DTD3_LEARNER_LEARNER_SERVICE_H_

#include <cstdint>
#include <memory>

#include "common/util/stop_token.h"
#include "idl/config.pb.h"

namespace dtd3::metrics {
class Registry;
}
namespace dtd3::dds {
class DdsContext;
}

namespace dtd3::learner {

class Agent;

// What the service has done so far (as of its last status report, every run.status_period_s).
struct LearnerCounters {
  int64_t updates = 0;
  uint64_t weights_incarnation = 0;  // the first half of every bundle version it publishes
  uint64_t weights_version = 0;      // bundles published in this incarnation
  uint64_t samples_consumed = 0;
  uint64_t rejected_batches = 0;   // wrong layout, dimensions, sizes or request id
  uint64_t rejected_episodes = 0;  // negative or non-finite cost or return, another format
  uint64_t foreign_batches = 0;    // sample batches of a writer other than the replay server's (dds::SourcePin)
  uint64_t duplicate_episodes = 0;  // episode reports re-sent by their writer, counted once
  uint64_t expired_requests = 0;   // re-issued after 30 s unanswered
  uint64_t episodes = 0;           // episode reports taken
  bool replay_present = false;     // a replay server's endpoints are matched
};

// One learner, built from its parts:
//   `agent`  its core (MakeLearnerAgent builds the configured one);
//   `dds`    the participant its topics open on (not owned; outlives it);
//   `stop`   ends Run, as does the process-wide stop (SIGINT/SIGTERM).
// `config` gives the run's settings (layout, batch size, requests in flight,
// publishing, checkpoints in <run.run_dir>/checkpoint, run.budget_updates).
// `metrics` (may be null) receives every status's numbers (--metrics-port).
class LearnerService {
 public:
  LearnerService(const config::Config& config, int learner_id, std::unique_ptr<Agent> agent, dds::DdsContext* dds,
                 util::StopToken stop, metrics::Registry* metrics = nullptr);
  ~LearnerService();
  LearnerService(const LearnerService&) = delete;
  LearnerService& operator=(const LearnerService&) = delete;

  // Trains until stopped or run.budget_updates updates; resumes from the
  // checkpoint first if there is one. Returns 0. Call once.
  int Run();
  // Safe from any thread, while Run runs or after.
  LearnerCounters Counters() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

// The agent `config` describes, for the run's transition layout.
std::unique_ptr<Agent> MakeLearnerAgent(const config::Config& config);

// `dtd3 learner`: the service on its own participant, until
// util::StopRequested() or the budget.
int RunLearnerService(const config::Config& config, int learner_id, metrics::Registry* metrics = nullptr);

}  // namespace dtd3::learner

#endif  // DTD3_LEARNER_LEARNER_SERVICE_H_
