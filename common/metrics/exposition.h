// Registry: the latest value of every counter and gauge a process exports,
// rendered in the Prometheus text exposition format, version 0.0.4
// (https://prometheus.io/docs/instrumenting/exposition_formats/):
//
//   # HELP dtd3_replay_inserted_total Transitions stored since start.
//   # TYPE dtd3_replay_inserted_total counter
//   dtd3_replay_inserted_total{role="replay",id="0",host="h",incarnation="7"} 42
//
// Transport-free: MetricsServer (metrics_server.h) serves Render() over
// HTTP; StatusMetrics (status_metrics.h) fills a registry from a role's
// status JSON. Values are set, not incremented: a counter is the absolute
// count the role keeps anyway (monotonic for the life of the process).
//
// Thread-safe: one mutex; Set is O(log n) in the number of series, Render
// O(n). Names are chosen by our code, not by outside input, so a bad metric
// or label name (not [a-zA-Z_:][a-zA-Z0-9_:]*, resp. [a-zA-Z_][a-zA-Z0-9_]*),
// a counter whose name does not end in `_total`, or a name redeclared with
// another type or help is a DTD3_CHECK failure. Label values are free text
// and escaped.
#ifndef DTD3_COMMON_METRICS_EXPOSITION_H_
#define DTD3_COMMON_METRICS_EXPOSITION_H_

#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/util/mutex.h"

namespace dtd3::metrics {

enum class MetricType { kCounter, kGauge };

// Label name -> value, in the order they are rendered.
using Labels = std::vector<std::pair<std::string, std::string>>;

// The content type of Render()'s text (for an HTTP Content-Type header).
inline constexpr const char* kExpositionContentType = "text/plain; version=0.0.4; charset=utf-8";

class Registry {
 public:
  // Labels added first to every series (the process identity: role, id,
  // host, incarnation). Replaces earlier common labels.
  void SetCommonLabels(const Labels& labels);

  // Sets the series (name, labels) to `value`, declaring `name` with `type`
  // and `help` on first use.
  void Set(const std::string& name, MetricType type, const std::string& help, double value, const Labels& labels = {});

  // Families sorted by name, series by their labels; "" when empty.
  std::string Render() const;

 private:
  struct Family {
    MetricType type;
    std::string help;
    std::map<std::string, double> series;  // rendered extra labels -> value
  };
  mutable util::Mutex mu_;
  std::string common_labels_ GUARDED_BY(mu_);  // rendered, no braces
  std::map<std::string, Family> families_ GUARDED_BY(mu_);
};

// Label value escaping: backslash, double quote and newline.
std::string EscapeLabelValue(std::string_view value);
// HELP text escaping: backslash and newline.
std::string EscapeHelp(std::string_view help);
// A sample value: integers exactly (up to 2^53), others with 17 significant
// digits, "NaN", "+Inf", "-Inf".
std::string FormatValue(double value);
bool IsValidMetricName(std::string_view name);
bool IsValidLabelName(std::string_view name);

}  // namespace dtd3::metrics

#endif  // DTD3_COMMON_METRICS_EXPOSITION_H_
