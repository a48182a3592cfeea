// Training curves from a run's metrics.jsonl (written by `dtd3 launch`: one
// JSON object per line, {"time_ns":..,"role":..,"id":..,"status":{..}}).
// Records are taken in time_ns order (stable for equal times). The x axis of
// every point is the run's total env steps at that record: the sum over
// actors of each actor's latest `env_steps`, where an actor whose counter
// goes down (it restarted) keeps what it had counted before. Every numeric
// field of a learner status becomes a series against that axis; every
// numeric field of an actor status becomes a series of the sum over actors of
// each one's latest value, one point per actor status. Replay statuses are
// counted and otherwise unused.
//
// Two kinds of point are left out because the learner reports 0 for them
// before there is anything to average: episode statistics (`episode_*`,
// `*_rate`, `mean_speed_mps`) while the learner's `episodes` is 0, and
// `mean_q`, `critic_loss`, `actor_loss` while its `updates` is 0. Non-finite
// values (the roles print NaN/Inf as printf's nan/inf, which this parser
// accepts) are left out and counted.
//
// Errors: a line that is not a JSON object throws MetricsError naming the
// file, the line and the column; a JSON object without a numeric time_ns, a
// string role, a numeric id and an object status (or an actor status without
// a numeric env_steps, or an unknown role) is skipped and counted. Blank
// lines are ignored; no non-blank line at all, or no line with the fields,
// throws MetricsError. Pure functions; no I/O except LoadMetricsFile.
#ifndef DTD3_COMMON_PLOT_METRICS_SERIES_H_
#define DTD3_COMMON_PLOT_METRICS_SERIES_H_

#include <cstdint>
#include <istream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace dtd3::plot {

// Bad input: the message names the file, the line (when there is one) and
// what is wrong.
class MetricsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Series {
  std::vector<double> x;  // total env steps
  std::vector<double> y;
};

struct RunMetrics {
  // learner id -> field -> series; a field the learner reported is present
  // even if all its points were left out.
  std::map<uint32_t, std::map<std::string, Series>> learner;
  std::map<std::string, Series> actor_sum;  // field -> sum over actors
  double total_env_steps = 0;               // at the last record
  int lines = 0;                            // non-blank lines read
  int actor_records = 0, learner_records = 0, replay_records = 0;
  int skipped = 0;             // valid JSON without the fields
  int first_skipped_line = 0;  // 0 if none skipped
  std::string first_skipped_reason;
  int non_finite_values = 0;
};

// `name` is used in error messages (the file's path).
RunMetrics ParseMetrics(std::istream& in, const std::string& name);

// Opens `path` and parses it; throws MetricsError also if it is missing or
// unreadable.
RunMetrics LoadMetricsFile(const std::string& path);

}  // namespace dtd3::plot

#endif  // DTD3_COMMON_PLOT_METRICS_SERIES_H_
