// Fixed-seed evaluation of any BatchPolicy: the one evaluation path of the
// project (`dtd3 eval`), for the classical planner and learned policies.
//
// Episode e is always played from seed MixSeed(options.seed, e), whatever
// num_envs is, so reports are comparable between policies and runs. The
// policy is called once per tick for all live copies (batched, through
// ActCopies with the copies' ids), preceded by ObserveSensorFrames with the
// sensor frames of those rows; BeginEpisode(copy) follows every reset;
// AttachGroundTruth gets the copies before the first episode and is detached
// (nullptr, 0) before Evaluate returns. A traced episode also records what
// the policy's perception front end believes after each act call
// (TrackEstimates, outside the timed section). The wall-clock time of the policy
// calls is measured (steady clock) and reported per decision.
#ifndef DTD3_COMMON_EVAL_EVALUATOR_H_
#define DTD3_COMMON_EVAL_EVALUATOR_H_

#include <string>
#include <vector>

#include "common/env/types.h"
#include "common/eval/episode_trace.h"
#include "common/policy/batch_policy.h"
#include "idl/config.pb.h"
#include "idl/report.pb.h"

namespace dtd3::eval {

struct EvalOptions {
  int episodes = 200;
  uint64_t seed = 1;
  int num_envs = 16;
  int trace_episodes = 0;  // record traces of the first N episodes
};

struct EvalResult {
  std::vector<env::EpisodeMetrics> episodes;  // indexed by episode
  std::vector<EpisodeTrace> traces;           // first trace_episodes episodes
  int64_t decisions = 0;                      // rows the policy answered (copies x ticks)
  double decision_ms = 0.0;                   // mean wall-clock ms of the policy per decision
};

// The policy's dimensions must fit the environment (a DTD3_CHECK; `dtd3
// eval` checks a checkpoint's first).
EvalResult Evaluate(const config::EnvConfig& env, policy::BatchPolicy* policy, const EvalOptions& options);

// Table I aggregation: rates over all episodes; flight time, trajectory and
// energy over successful episodes (0 when there are none); cost over all.
report::EvalReport Aggregate(const std::vector<env::EpisodeMetrics>& episodes);

std::string ReportToJson(const report::EvalReport& report);
std::string ReportToMarkdown(const report::EvalReport& report);

// One CSV row per episode, in episode order, with a header line:
// episode,outcome,steps,cost,min_gap_m,return,flight_time_s. What a mean
// hides (which outcomes carry the cost, how close the failures came) is read
// from this (`dtd3 eval --episodes-csv`).
std::string EpisodesToCsv(const std::vector<env::EpisodeMetrics>& episodes);

}  // namespace dtd3::eval

#endif  // DTD3_COMMON_EVAL_EVALUATOR_H_
