// The training curves of one run directory, as drawn by `dtd3 plot` and at
// the end of `dtd3 launch`: <run_dir>/metrics.jsonl (see metrics_series.h)
// becomes one PNG per chart against total env steps, each titled with the
// run directory, plus overview.png with all of them in a grid:
//   episode_return.png   learner episode_return
//   outcome_rates.png    success_rate, collision_rate, out_of_bounds_rate,
//                        timeout_rate (those present), on [0, 1]
//   episode_cost.png     learner episode_cost
//   mean_q.png           learner mean_q
//   updates_per_s.png    learner updates_per_s
//   learner_time.png     learner time_update, time_wait_samples, ... (the
//                        fractions of its wall time, on [0, 1])
//   actor_time.png       actors' time_tick, time_pace, time_credit_wait, ...
//                        summed over actors
//   mean_speed_mps.png   learner mean_speed_mps
//   env_steps_per_s.png  actors' env_steps_per_s, summed over actors
// A chart is drawn when its field appears in at least one status (with
// "no data" if every point was left out); with several learners each is its
// own series.
#ifndef DTD3_COMMON_PLOT_RUN_PLOTS_H_
#define DTD3_COMMON_PLOT_RUN_PLOTS_H_

#include <string>
#include <vector>

#include "common/plot/metrics_series.h"

namespace dtd3::plot {

struct RunPlots {
  std::string metrics_path;
  RunMetrics metrics;
  std::vector<std::string> pngs;  // in the order written, overview.png last
};

// `out_dir` empty means <run_dir>/plots; it is created if needed. Throws
// MetricsError for bad input (no run directory, no metrics.jsonl, an empty
// file, a malformed line, nothing to plot) and std::runtime_error if a file
// cannot be written.
RunPlots PlotRun(const std::string& run_dir, const std::string& out_dir = "");

// One line for the user: what was read, how many lines were skipped and
// why (the first one).
std::string Summary(const RunPlots& plots);

}  // namespace dtd3::plot

#endif  // DTD3_COMMON_PLOT_RUN_PLOTS_H_
